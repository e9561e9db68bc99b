# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Sphinx configuration of the planet_gear_ros documentation (MyST Markdown).

rosdoc2 builds a package's Sphinx project from ``doc/``; locally,
``make docs`` builds it into ``build/docs``.  test/test_docs.py builds it
with warnings as errors, so a broken link or a page outside every toctree
fails the suite.
"""

project = 'planet_gear_ros'
author = 'planet_gear_ros maintainers'
copyright = '2026, planet_gear_ros maintainers'

extensions = ['myst_parser']
source_suffix = {'.md': 'markdown'}
root_doc = 'index'
exclude_patterns = ['_build']
# Headings become link targets (`page.md#a-heading`), as on GitHub.
myst_heading_anchors = 3
# `$` stays a shell prompt; the pages write formulas in plain text.
myst_enable_extensions = []
html_theme = 'alabaster'
