# Resect: `make demo` and `make test` are all a new user needs (Debian 12).
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
CORE_VENV := .venv-core
CORE_PY := $(CORE_VENV)/bin/python
SYSTEM_PYTHON := /usr/bin/python3
# the default python3 on PATH (not Debian's): the clean pip world for the headless core
CLEAN_PYTHON ?= $(shell command -v python3)
# proj-data: the EGM96 geoid grid (egm96_15.gtx) for the sea-level heights of image metadata
APT_PACKAGES := python3-qgis qgis python3-gdal gdal-bin python3-pyproj proj-data python3-numpy \
	python3-pytestqt python3-pytest python3-venv python3-pip xvfb zip qttools5-dev-tools
export QT_QPA_PLATFORM ?= offscreen

.PHONY: setup apt venv bytecode core-venv demo test test-full test-core lint zip bench screenshot figures clean

setup: apt venv bytecode

# apt: installs only what is missing (one dpkg query when everything is there)
apt:
	@missing=$$(for p in $(APT_PACKAGES); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
		echo "installing: $$missing"; \
		SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
		$$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi

venv: $(VENV)/.installed

# numpy is pinned to Debian's own (QGIS and GDAL are built against it): pip then picks the
# optional extras' versions (numba) that fit it instead of installing a second numpy
$(VENV)/.installed: pyproject.toml
	@[ -x $(PY) ] || $(SYSTEM_PYTHON) -m venv --system-site-packages $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check -e '.[test,metadata,progress,fast]' \
		"numpy==$$($(PY) -c 'import numpy; print(numpy.__version__)')"
	@touch $@

# the project's bytecode, compiled as pip compiles a regular install's: an editable install
# leaves it to the imports, and where PYTHONDONTWRITEBYTECODE is set they never write it (every
# process compiles resect's sources again: ≈ 0.1 s of a command's start). Only what changed.
bytecode: venv
	@$(PY) -m compileall -q -j 0 __init__.py __main__.py core plugin

core-venv: $(CORE_VENV)/.installed

$(CORE_VENV)/.installed: pyproject.toml
	@[ -x $(CORE_PY) ] || $(CLEAN_PYTHON) -m venv $(CORE_VENV)
	$(CORE_PY) -m pip install -q --disable-pip-version-check 'numpy>=2' pyproj pytest hypothesis numba
	$(CORE_PY) -m pip install -q --disable-pip-version-check --no-deps -e .
	@touch $@

demo: setup
	$(VENV)/bin/resect solve resources/examples/textbook/gcps.csv \
		--camera resources/examples/textbook/camera.json

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/flake8 --select=QGS __init__.py __main__.py core plugin  # the shipped plugin code

# everything: lint, the whole suite in Debian's QGIS world, the core again on current PyPI numpy
test: lint test-full test-core

test-full: setup
	$(PY) -m pytest -q tests

test-core: core-venv
	RESECT_CORE_ONLY=1 $(CORE_PY) -m pytest -q tests/core

zip:
	rm -rf build/zip resect.zip && mkdir -p build/zip/resect
	git ls-files metadata.txt LICENSE README.md __init__.py __main__.py core plugin resources \
		| grep -v -e '^resources/screenshot.png$$' -e '^resources/pose_in_use.png$$' -e '^resources/.*\.py$$' \
		| xargs -I{} cp --parents {} build/zip/resect/
	cd build/zip && zip -qr ../../resect.zip resect
	@echo "wrote resect.zip"

bench: setup
	$(PY) -m pip install -q --disable-pip-version-check -e '.[bench]' \
		"numpy==$$($(PY) -c 'import numpy; print(numpy.__version__)')"
	$(PY) bench/bench_single.py
	$(PY) bench/bench_solve.py
	$(PY) bench/bench_pose_use.py
	$(PY) bench/bench_cli.py

# the plugin window with the textbook example loaded and solved, rendered offscreen
screenshot: setup
	$(PY) tests/plugin/screenshot.py --out build/screenshot.png

# the README's figure of the pose in use (a line layer drawn in the photo through the pose; the
# camera and footprint on the map), from the example, offscreen
figures: setup
	$(PY) tests/plugin/figure_pose_use.py --out resources/pose_in_use.png

clean:
	rm -rf build resect.zip .pytest_cache .ruff_cache
