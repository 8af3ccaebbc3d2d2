"""Control of the PR2: mink IK, taught grasps, the grasp sequence, where to stand, driving."""

from transgrasp_env.control.arm_model import MAX_OBSTACLES, Obstacle
from transgrasp_env.control.base_drive import BaseDrive
from transgrasp_env.control.base_planner import (EDGES, Stand, along_limit, drive_path, stand_at,
                                                 standing_poses)
from transgrasp_env.control.grasp_planner import GraspPlan, PlanFailure, plan_grasp
from transgrasp_env.control.grasp_sequence import GraspOutcome, GraspSequence, Stage, run_grasp
from transgrasp_env.control.grasp_success import GraspEvaluation, evaluate
from transgrasp_env.control.gripper import Gripper
from transgrasp_env.control.ik import ArmIK, IKSolution
from transgrasp_env.control.stand_choice import Choice, executor_choice, plan_with_stands
from transgrasp_env.pr2.head import look_at

__all__ = ["EDGES", "MAX_OBSTACLES", "ArmIK", "BaseDrive", "Choice", "GraspEvaluation", "GraspOutcome",
           "GraspPlan", "GraspSequence", "Gripper", "IKSolution", "Obstacle", "PlanFailure",
           "Stage", "Stand", "along_limit", "drive_path", "evaluate", "executor_choice", "look_at",
           "plan_grasp", "plan_with_stands", "run_grasp", "stand_at", "standing_poses"]
