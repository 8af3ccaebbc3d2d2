"""Headless experiments that reproduce the thesis's tables."""

from transgrasp.experiments.detection_eval import (DetectionEvalConfig, match_candidates,
                                                       run_detection_eval)

__all__ = ["DetectionEvalConfig", "match_candidates", "run_detection_eval"]
