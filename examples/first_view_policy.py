"""A plug-in grasp policy, for
`transgrasp eval grasp --policy examples/first_view_policy.py:make_policy` or
`transgrasp demo --policy examples/first_view_policy.py:make_policy`:
the perception policy without its second chances — it never drives to look again and never
plans round the regions it saw at their measured bias — to measure what those are worth."""

from policies import PerceivedPolicyConfig, PerceptionGraspPolicy


def make_policy(target: str = "nearest", arm: str = "right",
                base_motion: bool = False) -> PerceptionGraspPolicy:
    """The task comes as keywords: the glass to lift, the arm, whether the base may move."""
    config = PerceivedPolicyConfig(max_looks=0, tightened=())
    return PerceptionGraspPolicy(target=target, arm=arm, base_motion=base_motion,
                                 config=config)
