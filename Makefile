# sun_sensor_ros developer entry points. Each target creates .venv and installs from PyPI.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-stamp
# Keep a make run's DDS traffic on this machine and away from other runs.
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST

.PHONY: venv demo test bench soak colcon docs clean

venv: $(STAMP)

$(STAMP): requirements.txt setup.py package.xml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r requirements.txt
	$(PY) -m pip install -q --no-deps -e .
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/sun_sensor_demo $(DEMO_ARGS)
	$(VENV)/bin/sun_sensor_demo --spacecraft $(DEMO_ARGS)

test: $(STAMP)
	$(PY) -m pytest -q -p no:cacheprovider test $(TEST_ARGS)

bench: $(STAMP)
	$(PY) bench/run.py $(BENCH_ARGS)

soak: $(STAMP)
	$(PY) bench/run.py --only soak $(BENCH_ARGS)

docs: $(STAMP)
	$(VENV)/bin/sphinx-build -q -W --keep-going -b html docs/api docs/_build/html
	@echo "API reference: docs/_build/html/index.html"

colcon: $(STAMP)
	$(VENV)/bin/colcon build --base-paths . --build-base build --install-base install

clean:
	rm -rf build install log .pytest_cache docs/_build docs/api/generated
