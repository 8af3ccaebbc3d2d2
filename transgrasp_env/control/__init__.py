"""Control of the PR2: mink IK, taught grasps, the grasp sequence, where to stand, driving."""

from transgrasp_env.control.arm_model import MAX_OBSTACLES, Obstacle
from transgrasp_env.control.base_drive import BaseDrive
from transgrasp_env.control.base_planner import (EDGES, Stand, along_limit, base_front, drive_path,
                                                 path_length, stand_at, standing_poses)
from transgrasp_env.control.grasp_planner import GraspPlan, PlanFailure, plan_grasp
from transgrasp_env.control.grasp_planning import GraspPlanner
from transgrasp_env.control.grasp_sequence import GraspOutcome, GraspSequence, Stage, run_grasp
from transgrasp_env.control.grasp_success import GraspEvaluation, evaluate
from transgrasp_env.control.gripper import Gripper
from transgrasp_env.control.ik import ArmIK, IKSolution
from transgrasp_env.control.stand_choice import Choice, arms_for
from transgrasp_env.pr2.head import look_at

__all__ = ["EDGES", "MAX_OBSTACLES", "ArmIK", "BaseDrive", "Choice", "GraspEvaluation",
           "GraspOutcome", "GraspPlan", "GraspPlanner", "GraspSequence", "Gripper", "IKSolution",
           "Obstacle", "PlanFailure", "Stage", "Stand", "along_limit", "arms_for", "base_front",
           "drive_path", "evaluate", "look_at", "path_length", "plan_grasp", "run_grasp",
           "stand_at", "standing_poses"]
