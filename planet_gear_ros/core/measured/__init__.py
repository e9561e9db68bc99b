# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Measured vibration: order tracking against the speed stream, run-up identification.

* :mod:`.orders`: the tracked lines (mesh harmonics l and sidebands m,
  orders l q + m per reference turn) and the reference angle integrated
  from the speed samples.
* :mod:`.tracking`: order amplitudes and phases over Hann blocks of whole
  reference turns (the angle-domain DFT without interpolation).
* :mod:`.stream`: chunks and speed samples in bounded memory: alignment,
  gaps, late and reordered chunks, refusals counted per kind.
* :mod:`.identify`: each line's amplitude over speed bins; resonance peaks,
  natural frequencies and damping ratios with their uncertainty.
* :mod:`.recordings`: CSV / NumPy files and rosbag2 recordings read into
  a stream (offline).

ROS-free and Rerun-free like the rest of ``core``; the node's part (a
``vibration`` subscription, the comparison with the virtual sensor) plugs
in with :class:`~.stream.VibrationStream` (``on_block``) and
:class:`~.identify.RunUpBins`.
"""
