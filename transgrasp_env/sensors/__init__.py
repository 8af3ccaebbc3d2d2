"""The head Kinect: RGB-D frames in which glass, dark and shiny things leave holes in depth."""

from transgrasp_env.sensors.frame import GroundTruth, KinectFrame
from transgrasp_env.sensors.kinect import KinectSensor
from transgrasp_env.sensors.kinect_config import KinectConfig

__all__ = ["GroundTruth", "KinectConfig", "KinectFrame", "KinectSensor"]
