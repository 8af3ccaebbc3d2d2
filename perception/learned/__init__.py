"""Learned perception (PyTorch; `pip install 'transgrasp[learn]'`): a glass segmenter that
detects glass from colour, or colour and depth, and a depth completer. The trained models
ship with the package; `transgrasp train` makes them again."""

from perception.learned.completer import LearnedCompleter
from perception.learned.frames import INPUTS, NET_SIZE, channels, downsampled
from perception.learned.instances import instance_labels, contacts_of
from perception.learned.network import NetworkSpec, UNet
from perception.learned.segmenter import LearnedSegmenter
from perception.learned.weights import (KINDS, SHIPPED_NAMES, WeightsError, load_model,
                                        new_model, read_record, save_model, shipped_path)

__all__ = ["INPUTS", "KINDS", "NET_SIZE", "SHIPPED_NAMES", "LearnedCompleter",
           "LearnedSegmenter", "NetworkSpec", "UNet", "WeightsError", "channels",
           "downsampled", "instance_labels", "load_model", "new_model", "contacts_of",
           "read_record", "save_model", "shipped_path"]
