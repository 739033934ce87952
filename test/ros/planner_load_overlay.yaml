# planner_load.test: a short deadline, so that a slow request is stopped within the test's time.
deadline: 3.0
threads: 2
