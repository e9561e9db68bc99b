# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""Entry point of ``python -m planet_gear_ros``."""

import sys

from planet_gear_ros.cli import main

sys.exit(main())
