"""Control of the PR2's arm, head and gripper: mink IK, taught grasps, the grasp sequence."""

from transgrasp_env.control.arm_model import MAX_OBSTACLES, Obstacle
from transgrasp_env.control.grasp_planner import GraspPlan, PlanFailure, plan_grasp
from transgrasp_env.control.grasp_sequence import GraspOutcome, GraspSequence, Stage, run_grasp
from transgrasp_env.control.grasp_success import GraspEvaluation, evaluate
from transgrasp_env.control.gripper import Gripper
from transgrasp_env.control.ik import ArmIK, IKSolution
from transgrasp_env.pr2.head import look_at

__all__ = ["MAX_OBSTACLES", "ArmIK", "GraspEvaluation", "GraspOutcome", "GraspPlan",
           "GraspSequence", "Gripper", "IKSolution", "Obstacle", "PlanFailure", "Stage",
           "evaluate", "look_at", "plan_grasp", "run_grasp"]
