# lidar_tracking front door. Every target installs what is missing and builds first.
#   make demo    run the pipeline headless on the default generated scenario
#   make test    every gtest and rostest; non-zero exit on any failure
SHELL := /bin/bash
ROOT := $(CURDIR)
WS ?= $(ROOT)/.ws
OUT ?= $(ROOT)/output
JOBS ?= 2
# Debian's ROS Python lives under /usr/bin/python3; a pyenv python first on PATH breaks catkin.
export PATH := /usr/bin:$(PATH)
# The package's tools go on PATH directly: rosrun would also find the copies that helper
# workspaces inside the source tree hold.
ENV := source $(WS)/devel/setup.bash && export PATH=$(WS)/devel/lib/lidar_tracking:$$PATH &&

.PHONY: deps build demo test scenario clean
SCENARIO ?= urban_intersection
SEED ?= 1
DURATION ?= 20

deps:
	@bash scripts/install_deps.sh

$(WS)/src/lidar_tracking:
	@mkdir -p $(WS)/src
	@ln -sfn $(ROOT) $(WS)/src/lidar_tracking

build: deps $(WS)/src/lidar_tracking
	@cd $(WS) && catkin_make -DCMAKE_BUILD_TYPE=Release -DCATKIN_ENABLE_TESTING=ON -j$(JOBS) \
	  > $(WS)/build.log 2>&1 || { tail -60 $(WS)/build.log; echo "build failed: full log in $(WS)/build.log"; exit 1; }
	@echo "build: ok ($(WS))"

demo: build
	@$(ENV) bash scripts/run_demo.sh "$(OUT)/demo"

test: build
	@$(ENV) bash scripts/run_tests.sh "$(WS)"

# make scenario SCENARIO=<preset> SEED=<n> OUT=<bag> [DURATION=<s>] [LIDAR=hdl64|argoverse]
SCENARIO_BAG = $(if $(filter $(ROOT)/output,$(OUT)),$(OUT)/$(SCENARIO)-$(SEED).bag,$(OUT))
scenario: build
	@mkdir -p $(dir $(SCENARIO_BAG))
	@$(ENV) make_scenario --preset $(SCENARIO) --seed $(SEED) --duration $(DURATION) \
	  --out $(SCENARIO_BAG) $(if $(LIDAR),--lidar $(LIDAR),)

clean:
	rm -rf $(WS) $(OUT)

# --- benchmark (issue 4) ---
# make bench [DATA=<kitti tracking dir>] [SEQ=0000] [PCL_EVERY=10] [BENCH_OUT=<dir>]
# Our stages vs PCL SACSegmentation + EuclideanClusterExtraction vs scikit-learn DBSCAN on real
# KITTI sweeps, plus the scaling run (plot in BENCH_OUT); last line of output is one JSON object.
DATA ?= $(ROOT)/../shared/data/kitti_tracking_0000
SEQ ?= 0000
PCL_EVERY ?= 10
BENCH_OUT ?= $(OUT)/bench
.PHONY: bench bench-data
bench-data:
	@test -d "$(DATA)/velodyne" || { echo "bench: no KITTI data at DATA=$(DATA) (expected $(DATA)/velodyne/$(SEQ)/*.bin); pass DATA=<kitti tracking dir>"; exit 2; }
bench: bench-data build
	@$(ENV) python3 scripts/bench.py --data "$(DATA)" --seq $(SEQ) --ws "$(WS)" --out "$(BENCH_OUT)" --pcl-every $(PCL_EVERY)

# --- evaluation (issue 4) ---
# make eval BAG=<bag>            run the pipeline on a bag in lockstep and score it
# make eval KITTI=<dir> [SEQ=0000] convert a KITTI tracking sequence first
# make eval-venv                 the venv with motmetrics / trackeval (scripts/setup_venv.sh)
# make test-python               pytest of the readers and the metric plumbing
SEQ ?= 0000
EVAL_PY := $(ROOT)/.venv/bin/python
.PHONY: eval eval-venv test-python
eval-venv:
	@bash scripts/setup_venv.sh
eval: build eval-venv
	@if [ -n "$(KITTI)" ]; then \
	  $(ENV) $(EVAL_PY) scripts/evaluate.py --kitti "$(KITTI)" --seq $(SEQ) --out "$(OUT)/eval/kitti_$(SEQ)"; \
	elif [ -n "$(BAG)" ]; then \
	  $(ENV) $(EVAL_PY) scripts/evaluate.py --bag "$(BAG)" --out "$(OUT)/eval/$$(basename "$(BAG)" .bag)"; \
	else echo "usage: make eval BAG=<bag> | make eval KITTI=<dir> [SEQ=0000]"; exit 2; fi
test-python: build eval-venv
	@mkdir -p $(WS)/build/test_results/lidar_tracking
	@$(ENV) $(EVAL_PY) -m pytest -q test/python --junitxml=$(WS)/build/test_results/lidar_tracking/pytest.xml
# --- end evaluation (issue 4) ---

# --- camera overlay and mask filter check (issue 8) ---
# make camera-check [BAG=<simulator bag>] [KITTI=<kitti tracking dir>] [SEQ=0000]
# Without BAG a 3 s default scenario is generated into $(OUT)/camera_check/; without KITTI the
# shared split is used when present. Last line of output is one JSON object.
CAMERA_BAG = $(OUT)/camera_check/urban_intersection-1-3s.bag
.PHONY: camera-check
camera-check: build
	@set -e; bag="$(BAG)"; kitti="$(KITTI)"; \
	if [ -z "$$bag" ]; then bag="$(CAMERA_BAG)"; mkdir -p "$$(dirname "$$bag")"; \
	  [ -f "$$bag" ] || { $(ENV) make_scenario --preset urban_intersection --seed 1 --duration 3 --out "$$bag"; }; fi; \
	if [ -z "$$kitti" ] && [ -d "$(DATA)/label_02" ]; then kitti="$(DATA)"; fi; \
	$(ENV) python3 scripts/camera_check.py --bag "$$bag" $${kitti:+--kitti "$$kitti" --seq $(SEQ)}
# --- end camera check ---

# --- the tracker's targets on several seeds of every preset (issue 7) ---
# make eval-seeds [EVAL_SEEDS=1,2,3] [EVAL_DURATION=20]   one table, the worst bag for every target
EVAL_SEEDS ?= 1,2,3
EVAL_DURATION ?= 20
.PHONY: eval-seeds
eval-seeds: build eval-venv
	@$(ENV) $(EVAL_PY) scripts/eval_seeds.py --out "$(OUT)/eval_seeds" --seeds $(EVAL_SEEDS) --duration $(EVAL_DURATION)
# --- end eval-seeds ---

# --- ground segmentation per preset (issue 5) ---
# make ground-eval [GROUND_DURATION=20] [GROUND_SEED=1]   both ground methods on every preset, one table
GROUND_DURATION ?= 20
GROUND_SEED ?= 1
.PHONY: ground-eval
ground-eval: build eval-venv
	@$(ENV) $(EVAL_PY) scripts/ground_eval.py --out "$(OUT)/ground_eval" --duration $(GROUND_DURATION) --seed $(GROUND_SEED)
