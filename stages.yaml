# The Watch-Try-Learn pipeline as data. `wtl stages` lists it, `wtl run` runs what is out of
# date, `wtl status` says why. Params here are the default preset (the CPU main job); the
# presets below override them.
stages:
  reacher_demos:
    fn: reacher_demos
    description: expert demonstrations on the reacher, 2 per task, meta-train/val/test splits
    params:
      n_train_tasks: 2000
      n_val_tasks: 100
      n_test_tasks: 200
      demos_per_task: 2
      seed: 0

presets:
  default: {}
  smoke:     # seconds; what the tests use
    reacher_demos: {n_train_tasks: 16, n_val_tasks: 4, n_test_tasks: 8, batch_envs: 8}
  paper:     # the paper's scale (appendix B): 10,000 meta-train / 1,000 meta-test tasks
    reacher_demos: {n_train_tasks: 10000, n_val_tasks: 100, n_test_tasks: 1000, batch_envs: 128}
