"""Data sets in the BOP format: seeded scenes seen by the simulated head Kinect."""

from transgrasp.dataset.generate import DatasetConfig, kinect_config, write_dataset

__all__ = ["DatasetConfig", "kinect_config", "write_dataset"]
