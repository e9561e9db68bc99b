# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
#
# make run    venv + install, start modal_node on config/gearbox.yaml
# make test   venv + install, run the pytest suite
# make bench  venv + install, run bench/run_all.py
# make docs   venv + install, renew the generated blocks of the docs, build doc/ (Sphinx,
#             MyST Markdown, warnings as errors) into build/docs; open build/docs/index.html
# The venv is laid out like a ROS install prefix (AMENT_PREFIX_PATH=.venv).

PYTHON ?= $(shell command -v python3.11 2>/dev/null || command -v python3)
VENV ?= .venv
VPY := $(VENV)/bin/python
PARAMS ?= config/gearbox.yaml
RECORDING ?= recordings/modal_node.rrd
PYTEST_ARGS ?=

export AMENT_PREFIX_PATH := $(abspath $(VENV))
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
export PIP_DISABLE_PIP_VERSION_CHECK := 1

.PHONY: venv install run test bench docs clean

venv: $(VENV)/.stamp

$(VENV)/.stamp: requirements.txt setup.py setup.cfg package.xml
	@if [ -x $(VPY) ] && [ "$$($(VPY) -c 'import sys; print(sys.version_info[:2])')" = "$$($(PYTHON) -c 'import sys; print(sys.version_info[:2])')" ]; then \
		echo "reusing $(VENV)"; \
	else \
		rm -rf $(VENV) && $(PYTHON) -m venv $(VENV); \
	fi
	$(VPY) -m pip install --quiet --upgrade pip
	$(VPY) -m pip install --quiet -r requirements.txt
	touch $@

# Plain (non-editable) reinstall of the current source every time: cheap,
# and it also installs data_files (share/..., lib/planet_gear_ros/modal_node)
# exactly as a user's `pip install .` would.
install: venv
	$(VPY) -m pip install --quiet --no-deps --no-build-isolation --force-reinstall .

# The recording's directory is the node's recording directory (read-only at
# run time); overwriting is allowed so that a second `make run` replaces the
# recording of the first.
run: install
	exec $(VENV)/lib/planet_gear_ros/modal_node --ros-args \
		--params-file $(PARAMS) -p rerun_recording_dir:=$(abspath $(dir $(RECORDING))) \
		-p rerun_recording_path:=$(notdir $(RECORDING)) -p rerun_recording_overwrite:=true

test: install
	$(VPY) -m pytest test $(PYTEST_ARGS)

bench: install
	$(VPY) bench/run_all.py

docs: install
	$(VPY) doc/generated_blocks.py
	$(VPY) -m sphinx -W --keep-going -q -b html doc build/docs

clean:
	rm -rf $(VENV) build install log recordings *.egg-info .pytest_cache \
		.hypothesis bench/results
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
