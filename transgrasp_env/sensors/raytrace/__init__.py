"""The ray-traced Kinect v1 (`KinectConfig(model="raytraced")`), on Mitsuba 3 (the
`raytrace` extra): structured light through refracting glass, no rule per material."""

from transgrasp_env.sensors.raytrace.mitsuba_setup import VARIANT, RaytraceUnavailable, mitsuba
from transgrasp_env.sensors.raytrace.raytrace_config import RaytraceConfig
from transgrasp_env.sensors.raytrace.raytraced_kinect import RaytracedKinect

__all__ = ["VARIANT", "RaytraceConfig", "RaytraceUnavailable", "RaytracedKinect", "mitsuba"]
