# mbcbf: `make demo` runs the demo on the simulated robot, `make test` runs every test.
# Both install what is missing first (apt packages, .venv, catkin build) and are safe to rerun.
SHELL := /bin/bash
ROOT := $(abspath .)
VENV := $(ROOT)/.venv
PY := $(VENV)/bin/python
# hidden dir: roslib skips dot-dirs, so the src/mbcbf -> repo symlink does not make resources ambiguous
WS := $(ROOT)/.catkin_ws
STAMPS := $(ROOT)/build/stamps
RUN := bash $(ROOT)/scripts/with_env.sh
# make demo SCENE=building: the building of config/maps/building.yaml (corridor, 0.9 m door, room; default: the cone)
SCENE ?= cone
DURATION ?= 60
# make demo OBSTACLES=sensed: obstacles from the simulated cameras through the tracker (default: the YAML cone)
OBSTACLES ?= yaml
# make demo WALLS_AS_DISCS=0.2: the map's walls reach the filter as discs 0.2 m apart (for a discs-only filter)
WALLS_AS_DISCS ?= 0.0
OUT ?= $(ROOT)/out/demo-$(shell date +%Y%m%d-%H%M%S)

APT_PACKAGES := ros-core-dev python3-rospy python3-rostest python3-rosbag python3-roslaunch \
  rosbash catkin ros-message-generation ros-message-runtime \
  ros-std-msgs ros-geometry-msgs ros-sensor-msgs ros-nav-msgs ros-visualization-msgs \
  python3-std-msgs python3-geometry-msgs python3-sensor-msgs python3-nav-msgs \
  python3-visualization-msgs libstd-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev \
  libnav-msgs-dev libvisualization-msgs-dev python3-tf2-ros python3-tf2-msgs ros-tf2-msgs \
  libtf2-msgs-dev python3-tf2-sensor-msgs python3-laser-geometry \
  rviz xvfb x11-apps imagemagick python3-venv python3-catkin-pkg \
  build-essential cmake

.PHONY: setup apt venv catkin test lint unit reproduce rostest launch-check demo bench clean
setup: apt venv catkin

apt: $(STAMPS)/apt
$(STAMPS)/apt: Makefile
	@missing=$$(for p in $(APT_PACKAGES); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null \
	  | grep -q 'install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "apt: installing $$missing"; \
	  apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $$missing; \
	fi
	@mkdir -p $(STAMPS) && touch $@

venv: $(STAMPS)/venv
$(STAMPS)/venv: requirements.txt $(STAMPS)/apt
	test -x $(PY) || /usr/bin/python3 -m venv --system-site-packages $(VENV)
	$(PY) -m pip install --disable-pip-version-check -q -r requirements.txt
	echo "$(ROOT)/src" > $$($(PY) -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/mbcbf-src.pth
	printf '#!%s\nimport sys\nfrom mbcbf.cli import main\nsys.exit(main())\n' "$(PY)" > $(VENV)/bin/mbcbf && chmod +x $(VENV)/bin/mbcbf
	@mkdir -p $(STAMPS) && touch $@

catkin: $(STAMPS)/catkin
$(STAMPS)/catkin: $(STAMPS)/venv CMakeLists.txt package.xml setup.py $(wildcard msg/*.msg)
	mkdir -p $(WS)/src && ln -sfn $(ROOT) $(WS)/src/mbcbf
	cd $(WS) && PATH=$(VENV)/bin:$$PATH catkin_make --force-cmake --cmake-args -DPYTHON_EXECUTABLE=$(PY) \
	  -DCATKIN_ENABLE_TESTING=OFF > $(ROOT)/build/catkin.log 2>&1 || { tail -40 $(ROOT)/build/catkin.log; exit 1; }
	@touch $@

lint: setup
	$(VENV)/bin/ruff check src test scripts nodes/*
	$(VENV)/bin/vermin -t=3.8- --no-tips --violations --eval-annotations src nodes test scripts

unit: setup  # every test but the intention model's full retrain, one worker per core (pytest-xdist)
	$(RUN) python -m pytest -q -n auto --dist loadfile --durations=25 -m "not reproduce" test

reproduce: setup  # the shipped intention model regenerated from its metadata and retrained (~10 min; .ci/run runs it)
	$(RUN) python -m pytest -q -m reproduce test/test_intent_reproduce.py

rostest: setup
	$(RUN) bash scripts/run_rostests.sh

launch-check: setup
	$(RUN) python scripts/check_launch.py

test: lint unit launch-check rostest

bench: setup
	$(RUN) python -m mbcbf.bench

test-osqp06: setup  # the QP under osqp 0.6 (ROS Noetic's API) in a throwaway venv under /tmp
	bash scripts/test_osqp06.sh

demo: setup
	OBSTACLES="$(OBSTACLES)" SCENE="$(SCENE)" WALLS_AS_DISCS="$(WALLS_AS_DISCS)" $(RUN) bash scripts/demo.sh "$(DURATION)" "$(OUT)"

clean:
	rm -rf build out .pytest_cache
