# point_push — developer entry points (Debian bookworm).
#
#   make demo    build, then push the box in the simulated world with the whole ROS stack
#                (build/demo/: demo.png, outcome.json; GUI=1 opens rviz)
#   make figures build, then recompute case study 1, the curved fence, planning and control
#                (build/case-study-1/, build/curved-fence/, build/planning/, build/control/)
#   make test    build, then build and run all unit tests (gtest) and ROS tests (rostest); the
#                verdict is catkin_test_results'
#   make bench   build, then run the Google Benchmark executables (BENCH_ARGS=... passed on)
#   make build   install missing Debian packages, then catkin_make in build/ws
#   make deps    install missing Debian packages (silent when everything is present)
#   make format  clang-format -i the C++ sources (src/, include/, test/; .clang-format)
#   make clean   remove build/
#
# BUILD=DIR (on the command line) puts everything above in DIR instead of build/: the workspace
# DIR/ws, DIR/bin/point_push, the test results and the demo output. Two builds that run at the
# same time need two BUILD directories (two catkin_make runs in one workspace corrupt each other),
# e.g. `make test BUILD=/tmp/pp_build`.

# --------------------------------------------------------------------------------------
# Debian packages (one variable, one line per group)
# --------------------------------------------------------------------------------------
# compiler and build tools
DEB_PACKAGES := build-essential cmake
# ROS 1: catkin (catkin_make, catkin_test_results) and the core dev packages
# (roscpp, rostest, rosbag, message generation, common msgs)
DEB_PACKAGES += catkin ros-core-dev
# tf2 (the sim node's and the tracker's frames); actionlib (the controller's push_box action)
DEB_PACKAGES += libtf2-ros-dev libactionlib-dev
# core library: YAML configuration, linear algebra, the planner's NLP solver (Ipopt 3.11),
# the feedback table's Delaunay triangulation (CGAL 5.5, header-only; it depends on libgmp-dev
# and libmpfr-dev, which it needs), the simulated world (MuJoCo 2.2), the approach planner (OMPL 1.5)
DEB_PACKAGES += libyaml-cpp-dev libeigen3-dev coinor-libipopt-dev libcgal-dev libmujoco-dev libompl-dev
# LAPACK (the planner's dense KKT solver: Bunch-Kaufman LDL^T for Ipopt's small systems)
DEB_PACKAGES += liblapack-dev
# OpenCV's imgproc (the tracker's robust face fit, cv::fitLine; it brings libopencv-core-dev)
DEB_PACKAGES += libopencv-imgproc-dev
# Ceres Solver (identify: the friction fit's robust least squares and its covariance)
DEB_PACKAGES += libceres-dev
# unit tests and micro-benchmarks; catkin_lint (package_lint_test); clang-format (format_test,
# make format)
DEB_PACKAGES += libgtest-dev libbenchmark-dev catkin-lint clang-format
# the viewer (make demo GUI=1, the launch files' rviz:=true)
DEB_PACKAGES += rviz
# figures and scripts (Debian's python3, not whatever python3 is first on PATH)
DEB_PACKAGES += python3-matplotlib python3-numpy python3-yaml

# --------------------------------------------------------------------------------------
# Settings
# --------------------------------------------------------------------------------------
SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := build

# A non-Debian python3 (pyenv, conda, ...) earlier on PATH lacks catkin_pkg/matplotlib:
# make Debian's interpreter and tools win for everything run from here.
export PATH := /usr/bin:/bin:$(PATH)
# Headless plotting (CI, ssh).
export MPLBACKEND ?= Agg

ROOT         := $(patsubst %/,%,$(dir $(abspath $(lastword $(MAKEFILE_LIST)))))
# Set from the command line only (`make test BUILD=/tmp/x`), not from the environment: a
# variable as generic as BUILD is too often set for something else. Made absolute, since the
# workspace's source symlink and catkin_make -C must not depend on the current directory.
BUILD        := $(ROOT)/build
override BUILD := $(abspath $(BUILD))
# How messages name BUILD: "build" for the default, the absolute path otherwise.
BUILD_SHOWN  := $(patsubst $(ROOT)/%,%,$(BUILD))
WS           := $(BUILD)/ws
DEVEL_BIN    := $(WS)/devel/lib/point_push
TEST_RESULTS := $(WS)/build/test_results
# catkin_make's install space (its default: the workspace's install/; CMAKE_INSTALL_PREFIX, which
# install_test is compiled with).
INSTALL      := $(WS)/install
INSTALL_SHOWN := $(patsubst $(ROOT)/%,%,$(INSTALL))
JOBS         ?= 2
BENCH_ARGS   ?=

PYTHON       := /usr/bin/python3
CATKIN_MAKE  := $(PYTHON) /usr/bin/catkin_make -C $(WS) \
                -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=$(PYTHON)
SUDO         := $(shell [ "$$(id -u)" -eq 0 ] || echo sudo)
APT_GET      := $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get -y -q

.PHONY: all deps build test demo figures bench format clean

all: build

# --------------------------------------------------------------------------------------
# deps: install what dpkg does not report as installed; apt-get update only if the
# plain install fails (e.g. empty package lists on a fresh machine).
# --------------------------------------------------------------------------------------
deps:
	@missing=""; \
	for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${db:Status-Status}\n' "$$p" 2>/dev/null | grep -qx installed \
	    || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing missing Debian packages:$$missing"; \
	  $(APT_GET) install $$missing \
	    || { $(APT_GET) update && $(APT_GET) install $$missing; }; \
	fi

# --------------------------------------------------------------------------------------
# build: a catkin workspace $(BUILD)/ws whose src/point_push is a directory of absolute
# symlinks to this repo's top-level entries, all but build/ (absolute, so that BUILD may be
# anywhere). Linking the repo itself would put a loop in the package (build/ws/src/point_push
# -> the repo -> build/...), and roslaunch, which walks the package following links, would then
# find every launch file many times over. $(BUILD)/CATKIN_IGNORE keeps package crawlers out of
# the build directory.
# --------------------------------------------------------------------------------------
build: deps
	@mkdir -p $(WS)/src $(BUILD)/bin
	@touch $(BUILD)/CATKIN_IGNORE
	@if [ -L $(WS)/src/point_push ]; then rm $(WS)/src/point_push; fi
	@mkdir -p $(WS)/src/point_push
	@find $(WS)/src/point_push -maxdepth 1 -xtype l -delete
	@for e in $(ROOT)/* $(ROOT)/.ci; do \
	  [ "$$(basename $$e)" = build ] || [ "$$e" = "$(BUILD)" ] || ln -sfn $$e $(WS)/src/point_push/; \
	done
	$(CATKIN_MAKE) -j$(JOBS)
	@ln -sfn ../ws/devel/lib/point_push/point_push $(BUILD)/bin/point_push
	@echo "CLI: $(BUILD_SHOWN)/bin/point_push"

# --------------------------------------------------------------------------------------
# test: `catkin_make run_tests` exits 0 even when tests fail, so the verdict (and the
# exit status) comes from catkin_test_results; zero tests is a failure too. The gtests (no
# master, no real-time world) run JOBS at a time; the rostests one at a time after them, on an
# otherwise quiet machine (their MuJoCo world runs in real time).
# The "N passed, N failed" line (and the list of failed tests) counts <testcase> elements
# in the result XML ourselves: catkin 0.8.10's catkin_test_results counts every gtest
# >= 1.10 test twice (the <testsuites> root and its <testsuite> children both carry
# totals), so only its exit status is used.
# Result files (in $(TEST_RESULTS)/point_push/): gtest-<name>.xml per test/core or plain
# test/ros gtest; per test/ros/<name>.test, rostest writes rostest-test_ros_<name>.xml, one
# <testcase> per <test> node that only says whether it ran (fixture nodes launched, results
# written, time-limit kept: it passes when the test node's own tests fail), and the test
# node's own gtest XML, rosunit-<test-name>.xml, with its test cases. Those test cases are
# counted; a rostest wrapper case is counted only when it fails (a crash, a time-out, a
# node that did not launch), so a passing .test is not counted once more.
# ROS_HOME (rostest's and the nodes' logs) is kept inside BUILD, not in ~/.ros.
# Before the tests run, `catkin_make install` fills $(INSTALL) (emptied first, so that a file the
# install rules no longer list is not left over): install_test runs the package from there.
# install/fast, the install rules without the dependency check of every target (18 s against
# 0.5 s on 2 busy cores): `build`, a prerequisite, has just built all that `install` copies (the
# tests are not part of it).
# --------------------------------------------------------------------------------------
define TEST_SUMMARY_PY
import glob, os, sys
import xml.etree.ElementTree as ET
passed = failed = skipped = 0
for path in sorted(glob.glob(os.path.join(sys.argv[1], "**", "*.xml"), recursive=True)):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        print("unreadable test result %s: %s" % (path, e))
        failed += 1
        continue
    rostest_wrapper = os.path.basename(path).startswith("rostest-")
    for case in root.iter("testcase"):
        if case.find("failure") is not None or case.find("error") is not None:
            failed += 1
            print("FAILED: %s.%s  (%s)" % (case.get("classname"), case.get("name"),
                                          os.path.relpath(path, sys.argv[1])))
            if rostest_wrapper:  # why the .test failed as a whole: rostest's message
                problem = case.find("failure")
                if problem is None:
                    problem = case.find("error")
                text = (problem.get("message") or problem.text or "").strip()
                print("  %s" % text.splitlines()[0][:300] if text else "  (no message)")
        elif rostest_wrapper:
            continue
        elif (case.get("status") == "notrun" or case.get("result") == "skipped"
              or case.find("skipped") is not None):
            skipped += 1
        else:
            passed += 1
if skipped:
    print("%d skipped" % skipped)
print("%d passed, %d failed" % (passed, failed))
if passed + failed == 0:
    print("make test: no tests ran", file=sys.stderr)
sys.exit(0 if passed + failed > 0 and failed == 0 else 1)
endef
export TEST_SUMMARY_PY

test: export ROS_HOME := $(BUILD)/ros
test: build
	@rm -rf $(TEST_RESULTS)
	$(CATKIN_MAKE) tests -j$(JOBS)
	@echo "make test: catkin_make install into $(INSTALL_SHOWN) (for install_test; log: $(INSTALL_SHOWN).log)"
	@rm -rf $(INSTALL)
	@$(CATKIN_MAKE) install/fast > $(INSTALL).log 2>&1 || { tail -30 $(INSTALL).log >&2; exit 1; }
	$(CATKIN_MAKE) run_tests_point_push_gtest -j$(JOBS)
	$(CATKIN_MAKE) run_tests_point_push_rostest -j1
	@rc=0; catkin_test_results $(TEST_RESULTS) > /dev/null || rc=$$?; \
	src=0; $(PYTHON) -c "$$TEST_SUMMARY_PY" $(TEST_RESULTS) || src=$$?; \
	[ "$$rc" -eq 0 ] && [ "$$src" -eq 0 ]

# --------------------------------------------------------------------------------------
# demo: the README quick start. The whole system in the simulated world (launch/sim.launch:
# MuJoCo world with the simulated Hokuyo, box tracker, planner, controller with the feedback
# table, push_goal client): the default box from the thesis's start [-0.9, -0.7, 0.5] to the goal
# (1.2, 0, 0); writes $(BUILD)/demo/{paths.csv,outcome.json,demo.png}; the outcome JSON (from
# the world's true box pose) is the last line. Headless at DEMO_RATE x real time; GUI=1 opens
# rviz and runs in real time. Its own master on DEMO_PORT (not a roscore you may be running).
# figures: the thesis's figures and tables recomputed (case study 1, curved fence, planning,
# control) into $(BUILD)/<study>/.
# --------------------------------------------------------------------------------------
GUI       ?=
DEMO_RATE ?= 1.5
DEMO_PORT ?= 11611

demo: export ROS_HOME := $(BUILD)/ros
demo: build
	@rm -rf $(BUILD)/demo && mkdir -p $(BUILD)/demo
	@echo "make demo: the simulated push (log: $(BUILD_SHOWN)/demo/roslaunch.log) ..."
	@set +u && source $(WS)/devel/setup.bash && export ROS_MASTER_URI=http://localhost:$(DEMO_PORT) && \
	rc=0; roslaunch -p $(DEMO_PORT) point_push sim.launch exit_when_done:=true out_dir:=$(BUILD)/demo \
	  $(if $(GUI),rviz:=true rate_factor:=1.0,rate_factor:=$(DEMO_RATE)) > $(BUILD)/demo/roslaunch.log 2>&1 || rc=$$?; \
	grep -E "phase |push_goal: " $(BUILD)/demo/roslaunch.log | sed -e 's/\x1b\[[0-9;]*m//g' -e 's/^/  /' || true; \
	if [ ! -s $(BUILD)/demo/outcome.json ]; then \
	  echo "make demo: no outcome (roslaunch exit status $$rc); the end of the log:" >&2; \
	  tail -20 $(BUILD)/demo/roslaunch.log >&2; exit 1; fi
	@$(PYTHON) $(ROOT)/scripts/plot_demo.py $(BUILD)/demo | sed 's/^/  /'
	@cat $(BUILD)/demo/outcome.json

figures: build
	$(BUILD)/bin/point_push reproduce case-study-1 --out $(BUILD)/case-study-1
	$(BUILD)/bin/point_push reproduce curved-fence --out $(BUILD)/curved-fence
	$(BUILD)/bin/point_push reproduce planning --out $(BUILD)/planning
	$(BUILD)/bin/point_push reproduce control --out $(BUILD)/control
	@shopt -s nullglob; \
	for d in case-study-1 curved-fence planning control; do \
	  pngs=($(BUILD)/$$d/*.png); \
	  if [ $${#pngs[@]} -gt 0 ]; then \
	    echo "Figures ($(BUILD_SHOWN)/$$d/):"; printf '  %s\n' "$${pngs[@]}"; \
	  else echo "Results in $(BUILD_SHOWN)/$$d/ (no PNG figures were written)"; fi; \
	done

# --------------------------------------------------------------------------------------
# bench: one executable per test/bench/<name>_bench.cpp.
# --------------------------------------------------------------------------------------
bench: build
	@shopt -s nullglob; n=0; \
	for src in $(ROOT)/test/bench/*_bench.cpp; do \
	  b="$$(basename "$$src" .cpp)"; n=$$((n + 1)); \
	  echo "== $$b"; "$(DEVEL_BIN)/$$b" $(BENCH_ARGS); \
	done; \
	[ "$$n" -gt 0 ] || echo "make bench: no benchmarks in test/bench/"

format:
	cd $(ROOT) && find src include test -name '*.h' -o -name '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD)
