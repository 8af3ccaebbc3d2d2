"""The shipped models as factories (no arguments), by which the experiments and plug-in
paths name them: `perception.learned.shipped:segmenter_rgb` and so on."""

from __future__ import annotations

from perception.learned.completer import LearnedCompleter
from perception.learned.lda import LdaDetector
from perception.learned.segmenter import LearnedSegmenter


def segmenter_rgb() -> LearnedSegmenter:
    """The U-Net glass detector from colour alone."""
    return LearnedSegmenter("segmenter_rgb")


def segmenter_rgbd() -> LearnedSegmenter:
    """The U-Net glass detector from colour and the Kinect's depth."""
    return LearnedSegmenter("segmenter_rgbd")


def segmenter_rgb_raytraced() -> LearnedSegmenter:
    """The RGB detector fine-tuned on the ray-traced Kinect's (path-traced) colour images."""
    return LearnedSegmenter("segmenter_rgb_raytraced")


def segmenter_rgbd_raytraced() -> LearnedSegmenter:
    """The RGB-D detector fine-tuned on the ray-traced Kinect's frames."""
    return LearnedSegmenter("segmenter_rgbd_raytraced")


def completer() -> LearnedCompleter:
    """The U-Net depth completer."""
    return LearnedCompleter("completer")


def completer_raytraced() -> LearnedCompleter:
    """The depth completer fine-tuned on the ray-traced Kinect's frames."""
    return LearnedCompleter("completer_raytraced")


def lda() -> LdaDetector:
    """The thesis's LDA patch detector (colour alone)."""
    return LdaDetector("lda")
