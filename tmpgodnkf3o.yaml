default_targets:
- reacher_eval
- gripper_eval
stages:
  reacher_demos:
    fn: reacher_demos
    description: expert demonstrations on the reacher, 2 per task, meta-train/val/test
      splits
    params:
      n_train_tasks: 10000
      n_val_tasks: 100
      n_test_tasks: 200
      demos_per_task: 2
      seed: 0
  reacher_bc:
    fn: train_policy
    description: behaviour cloning, conditioned on nothing
    deps:
      demos: reacher_demos
    params:
      policy: bc
      steps: 7000
      batch_tasks: 100
      lr: 0.001
      lr_schedule: cosine
      seeds: &id001
      - 0
      - 1
      snapshots: 6
  reacher_mil:
    fn: train_policy
    description: meta-imitation, conditioned on one demo (the demo's last state)
    deps:
      demos: reacher_demos
    params:
      policy: mil
      steps: 7000
      batch_tasks: 100
      lr: 0.001
      lr_schedule: cosine
      seeds: *id001
      snapshots: 6
  reacher_mil_maml:
    fn: train_policy
    description: gradient-based meta-imitation (MAML MIL), one inner BC step on the
      demo
    deps:
      demos: reacher_demos
    params:
      policy: mil_maml
      steps: 7000
      batch_tasks: 100
      lr: 0.001
      lr_schedule: cosine
      seeds: *id001
      snapshots: 6
  reacher_wtl_trial:
    fn: train_policy
    description: WTL Phase I policy pi_I (Gaussian; its trials explore)
    deps:
      demos: reacher_demos
    params:
      policy: wtl_trial
      steps: 7000
      batch_tasks: 100
      lr: 0.001
      lr_schedule: cosine
      seeds: *id001
      snapshots: 6
  reacher_trials:
    fn: collect_trials
    description: pi_I's trials on every meta-train task, one per task and pi_I seed
    deps:
      demos: reacher_demos
      trial_policy: reacher_wtl_trial
    params:
      trials_per_task: 2
      conditioning_demo: any
      seed: 0
  reacher_wtl:
    fn: train_retrial
    description: WTL Phase II policy pi_II, conditioned on the demo, the trial and
      its rewards
    deps:
      demos: reacher_demos
      trials: reacher_trials
    params:
      policy: wtl
      steps: 7000
      batch_tasks: 100
      lr: 0.006
      lr_schedule: cosine
      seeds: *id001
      snapshots: 6
  reacher_rollouts:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve
      snapshots
    deps:
      demos: reacher_demos
      bc: reacher_bc
      mil: reacher_mil
      mil_maml: reacher_mil_maml
      wtl_trial: reacher_wtl_trial
      wtl: reacher_wtl
    params:
      split: meta_test
      curve_tasks: 50
      seed: 0
  reacher_eval:
    fn: score_meta_test
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts
  gripper_demos:
    fn: gripper_demos
    description: scripted demonstrations on the gripper suite, the 768 tasks and extra
      meta-train tasks
    params:
      demos_per_task: 2
      extra_train_tasks: 3
      seed: 0
  gripper_bc:
    fn: train_policy
    description: behaviour cloning on the gripper suite, conditioned on nothing
    deps:
      demos: gripper_demos
    params:
      policy: bc
      steps: 8000
      batch_tasks: 64
      target_steps: 10
      lr: 0.001
      lr_schedule: cosine
      seeds: &id002
      - 0
      - 1
      - 2
      snapshots: 4
      log_every: 500
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims: &id003
        - 256
        - 256
        layer_norm: true
        relative_action_dims: &id004
        - 0
        - 1
        - 2
  gripper_mil:
    fn: train_policy
    description: meta-imitation on the gripper suite, a temporal-conv embedding of
      one demo
    deps:
      demos: gripper_demos
    params:
      policy: mil
      steps: 8000
      batch_tasks: 64
      target_steps: 10
      lr: 0.001
      lr_schedule: cosine
      seeds: *id002
      snapshots: 4
      log_every: 500
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        demo_embedding: temporal_conv
  gripper_mil_maml:
    fn: train_policy
    description: MAML MIL on the gripper suite, one inner BC step on the demo
    deps:
      demos: gripper_demos
    params:
      policy: mil_maml
      steps: 8000
      batch_tasks: 32
      target_steps: 10
      lr: 0.001
      lr_schedule: cosine
      seeds: *id002
      snapshots: 4
      log_every: 500
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims:
        - 100
        - 100
        layer_norm: true
        relative_action_dims: *id004
  gripper_wtl_trial:
    fn: train_policy
    description: WTL Phase I policy pi_I on the gripper suite (MIL that samples its
      MDN)
    deps:
      demos: gripper_demos
    params:
      policy: wtl_trial
      steps: 8000
      batch_tasks: 64
      target_steps: 10
      lr: 0.001
      lr_schedule: cosine
      seeds: *id002
      snapshots: 4
      log_every: 500
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        demo_embedding: temporal_conv
  gripper_trials:
    fn: collect_trials
    description: pi_I's trials on every gripper meta-train task, per task and pi_I
      seed
    deps:
      demos: gripper_demos
      trial_policy: gripper_wtl_trial
    params:
      trials_per_task: 2
      batch_envs: 64
      conditioning_demo: first
      seed: 0
  gripper_wtl:
    fn: train_retrial
    description: WTL Phase II policy pi_II on the gripper suite (demo, trial and its
      rewards)
    deps:
      demos: gripper_demos
      trials: gripper_trials
    params:
      policy: wtl
      steps: 8000
      batch_tasks: 64
      target_steps: 10
      lr: 0.003
      lr_schedule: cosine
      seeds: *id002
      snapshots: 4
      log_every: 500
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
  gripper_rollouts:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on the 40 held-out gripper tasks, and
      the snapshots
    deps:
      demos: gripper_demos
      bc: gripper_bc
      mil: gripper_mil
      mil_maml: gripper_mil_maml
      wtl_trial: gripper_wtl_trial
      wtl: gripper_wtl
    params:
      split: meta_test
      curve_tasks: 40
      batch_envs: 40
      seed: 0
  gripper_eval:
    fn: score_meta_test
    description: results per family, paired differences, outcome matrix, Figures 4
      and 6
    deps:
      rollouts: gripper_rollouts
    params:
      summary_recording: true
  gripper_sac_finetune:
    fn: finetune_sac
    description: BC + SAC, RL fine-tuning of the BC policy per meta-test task, per
      trial budget
    deps:
      demos: gripper_demos
      bc: gripper_bc
    params:
      n_tasks: 8
      budgets:
      - 0
      - 1
      - 3
      - 10
      - 30
      - 100
      - 300
      - 500
      bc_seeds:
      - 0
      agents_per_task: 1
      eval_episodes: 10
      seed: 0
  gripper_bc_sac:
    fn: score_bc_sac
    description: BC + SAC's success per trial budget against WTL's one trial (Table
      1, Fig. 9)
    deps:
      finetune: gripper_sac_finetune
      rollouts: gripper_rollouts
  reacher_rollouts__reacher_bc_lr0.001:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve
      snapshots
    deps:
      demos: reacher_demos
      bc: reacher_bc
    params:
      split: meta_val
      curve_tasks: 50
      seed: 0
  reacher_eval__reacher_bc_lr0.001:
    fn: score_meta_test
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts__reacher_bc_lr0.001
    params:
      summary_recording: false
  reacher_rollouts__reacher_bc_lr0.00316:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve
      snapshots
    deps:
      demos: reacher_demos
      bc: reacher_bc__reacher_bc_lr0.00316
    params:
      split: meta_val
      curve_tasks: 50
      seed: 0
  reacher_eval__reacher_bc_lr0.00316:
    fn: score_meta_test
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts__reacher_bc_lr0.00316
    params:
      summary_recording: false
  reacher_bc__reacher_bc_lr0.00316:
    fn: train_policy
    description: behaviour cloning, conditioned on nothing
    deps:
      demos: reacher_demos
    params:
      policy: bc
      steps: 7000
      batch_tasks: 100
      lr: 0.00316
      lr_schedule: cosine
      seeds:
      - 0
      - 1
      snapshots: 6
  reacher_rollouts__reacher_bc_lr0.01:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve
      snapshots
    deps:
      demos: reacher_demos
      bc: reacher_bc__reacher_bc_lr0.01
    params:
      split: meta_val
      curve_tasks: 50
      seed: 0
  reacher_eval__reacher_bc_lr0.01:
    fn: score_meta_test
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts__reacher_bc_lr0.01
    params:
      summary_recording: false
  reacher_bc__reacher_bc_lr0.01:
    fn: train_policy
    description: behaviour cloning, conditioned on nothing
    deps:
      demos: reacher_demos
    params:
      policy: bc
      steps: 7000
      batch_tasks: 100
      lr: 0.01
      lr_schedule: cosine
      seeds:
      - 0
      - 1
      snapshots: 6
  reacher_rollouts__reacher_mil_lr0.001:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve
      snapshots
    deps:
      demos: reacher_demos
      mil: reacher_mil
    params:
      split: meta_val
      curve_tasks: 50
      seed: 0
  reacher_eval__reacher_mil_lr0.001:
    fn: score_meta_test
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts__reacher_mil_lr0.001
    params:
      summary_recording: false
  reacher_rollouts__reacher_mil_lr0.00316:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve
      snapshots
    deps:
      demos: reacher_demos
      mil: reacher_mil__reacher_mil_lr0.00316
    params:
      split: meta_val
      curve_tasks: 50
      seed: 0
  reacher_eval__reacher_mil_lr0.00316:
    fn: score_meta_test
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts__reacher_mil_lr0.00316
    params:
      summary_recording: false
  reacher_mil__reacher_mil_lr0.00316:
    fn: train_policy
    description: meta-imitation, conditioned on one demo (the demo's last state)
    deps:
      demos: reacher_demos
    params:
      policy: mil
      steps: 7000
      batch_tasks: 100
      lr: 0.00316
      lr_schedule: cosine
      seeds:
      - 0
      - 1
      snapshots: 6
  reacher_rollouts__reacher_mil_lr0.01:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve
      snapshots
    deps:
      demos: reacher_demos
      mil: reacher_mil__reacher_mil_lr0.01
    params:
      split: meta_val
      curve_tasks: 50
      seed: 0
  reacher_eval__reacher_mil_lr0.01:
    fn: score_meta_test
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts__reacher_mil_lr0.01
    params:
      summary_recording: false
  reacher_mil__reacher_mil_lr0.01:
    fn: train_policy
    description: meta-imitation, conditioned on one demo (the demo's last state)
    deps:
      demos: reacher_demos
    params:
      policy: mil
      steps: 7000
      batch_tasks: 100
      lr: 0.01
      lr_schedule: cosine
      seeds:
      - 0
      - 1
      snapshots: 6
  reacher_rollouts__reacher_wtl_trial_lr0.001:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve
      snapshots
    deps:
      demos: reacher_demos
      wtl_trial: reacher_wtl_trial
    params:
      split: meta_val
      curve_tasks: 50
      seed: 0
  reacher_eval__reacher_wtl_trial_lr0.001:
    fn: score_meta_test
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts__reacher_wtl_trial_lr0.001
    params:
      summary_recording: false
  reacher_rollouts__reacher_wtl_trial_lr0.00316:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve
      snapshots
    deps:
      demos: reacher_demos
      wtl_trial: reacher_wtl_trial__reacher_wtl_trial_lr0.00316
    params:
      split: meta_val
      curve_tasks: 50
      seed: 0
  reacher_eval__reacher_wtl_trial_lr0.00316:
    fn: score_meta_test
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts__reacher_wtl_trial_lr0.00316
    params:
      summary_recording: false
  reacher_wtl_trial__reacher_wtl_trial_lr0.00316:
    fn: train_policy
    description: WTL Phase I policy pi_I (Gaussian; its trials explore)
    deps:
      demos: reacher_demos
    params:
      policy: wtl_trial
      steps: 7000
      batch_tasks: 100
      lr: 0.00316
      lr_schedule: cosine
      seeds:
      - 0
      - 1
      snapshots: 6
  reacher_rollouts__reacher_wtl_trial_lr0.01:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve
      snapshots
    deps:
      demos: reacher_demos
      wtl_trial: reacher_wtl_trial__reacher_wtl_trial_lr0.01
    params:
      split: meta_val
      curve_tasks: 50
      seed: 0
  reacher_eval__reacher_wtl_trial_lr0.01:
    fn: score_meta_test
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts__reacher_wtl_trial_lr0.01
    params:
      summary_recording: false
  reacher_wtl_trial__reacher_wtl_trial_lr0.01:
    fn: train_policy
    description: WTL Phase I policy pi_I (Gaussian; its trials explore)
    deps:
      demos: reacher_demos
    params:
      policy: wtl_trial
      steps: 7000
      batch_tasks: 100
      lr: 0.01
      lr_schedule: cosine
      seeds:
      - 0
      - 1
      snapshots: 6
  reacher_rollouts__reacher_mil_maml_lr0.001:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve
      snapshots
    deps:
      demos: reacher_demos
      mil_maml: reacher_mil_maml
    params:
      split: meta_val
      curve_tasks: 50
      seed: 0
  reacher_eval__reacher_mil_maml_lr0.001:
    fn: score_meta_test
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts__reacher_mil_maml_lr0.001
    params:
      summary_recording: false
  reacher_rollouts__reacher_mil_maml_lr0.00316:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve
      snapshots
    deps:
      demos: reacher_demos
      mil_maml: reacher_mil_maml__reacher_mil_maml_lr0.00316
    params:
      split: meta_val
      curve_tasks: 50
      seed: 0
  reacher_eval__reacher_mil_maml_lr0.00316:
    fn: score_meta_test
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts__reacher_mil_maml_lr0.00316
    params:
      summary_recording: false
  reacher_mil_maml__reacher_mil_maml_lr0.00316:
    fn: train_policy
    description: gradient-based meta-imitation (MAML MIL), one inner BC step on the
      demo
    deps:
      demos: reacher_demos
    params:
      policy: mil_maml
      steps: 7000
      batch_tasks: 100
      lr: 0.00316
      lr_schedule: cosine
      seeds:
      - 0
      - 1
      snapshots: 6
  reacher_rollouts__reacher_mil_maml_lr0.01:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve
      snapshots
    deps:
      demos: reacher_demos
      mil_maml: reacher_mil_maml__reacher_mil_maml_lr0.01
    params:
      split: meta_val
      curve_tasks: 50
      seed: 0
  reacher_eval__reacher_mil_maml_lr0.01:
    fn: score_meta_test
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts__reacher_mil_maml_lr0.01
    params:
      summary_recording: false
  reacher_mil_maml__reacher_mil_maml_lr0.01:
    fn: train_policy
    description: gradient-based meta-imitation (MAML MIL), one inner BC step on the
      demo
    deps:
      demos: reacher_demos
    params:
      policy: mil_maml
      steps: 7000
      batch_tasks: 100
      lr: 0.01
      lr_schedule: cosine
      seeds:
      - 0
      - 1
      snapshots: 6
presets:
  default: {}
  smoke:
    reacher_demos:
      n_train_tasks: 16
      n_val_tasks: 4
      n_test_tasks: 8
      batch_envs: 8
    reacher_bc:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    reacher_mil:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    reacher_mil_maml:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    reacher_wtl_trial:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    reacher_trials:
      batch_envs: 8
    reacher_wtl:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    reacher_rollouts:
      curve_tasks: 4
      batch_envs: 8
    gripper_demos:
      extra_train_tasks: 1
      train_sets: 2
      val_sets: 1
      test_sets: 1
      batch_envs: 8
    gripper_bc: &id005
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    gripper_mil: *id005
    gripper_mil_maml: *id005
    gripper_wtl_trial: *id005
    gripper_trials:
      trials_per_task: 1
      batch_envs: 16
    gripper_wtl: *id005
    gripper_rollouts:
      curve_tasks: 4
      batch_envs: 8
    gripper_sac_finetune:
      n_tasks: 2
      budgets:
      - 0
      - 2
      eval_episodes: 2
      batch_size: 32
      workers: 1
    reacher_rollouts__reacher_bc_lr0.001:
      curve_tasks: 4
      batch_envs: 8
    reacher_rollouts__reacher_bc_lr0.00316:
      curve_tasks: 4
      batch_envs: 8
    reacher_bc__reacher_bc_lr0.00316:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    reacher_rollouts__reacher_bc_lr0.01:
      curve_tasks: 4
      batch_envs: 8
    reacher_bc__reacher_bc_lr0.01:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    reacher_rollouts__reacher_mil_lr0.001:
      curve_tasks: 4
      batch_envs: 8
    reacher_rollouts__reacher_mil_lr0.00316:
      curve_tasks: 4
      batch_envs: 8
    reacher_mil__reacher_mil_lr0.00316:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    reacher_rollouts__reacher_mil_lr0.01:
      curve_tasks: 4
      batch_envs: 8
    reacher_mil__reacher_mil_lr0.01:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    reacher_rollouts__reacher_wtl_trial_lr0.001:
      curve_tasks: 4
      batch_envs: 8
    reacher_rollouts__reacher_wtl_trial_lr0.00316:
      curve_tasks: 4
      batch_envs: 8
    reacher_wtl_trial__reacher_wtl_trial_lr0.00316:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    reacher_rollouts__reacher_wtl_trial_lr0.01:
      curve_tasks: 4
      batch_envs: 8
    reacher_wtl_trial__reacher_wtl_trial_lr0.01:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    reacher_rollouts__reacher_mil_maml_lr0.001:
      curve_tasks: 4
      batch_envs: 8
    reacher_rollouts__reacher_mil_maml_lr0.00316:
      curve_tasks: 4
      batch_envs: 8
    reacher_mil_maml__reacher_mil_maml_lr0.00316:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    reacher_rollouts__reacher_mil_maml_lr0.01:
      curve_tasks: 4
      batch_envs: 8
    reacher_mil_maml__reacher_mil_maml_lr0.01:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
  vision:
    gripper_demos:
      images: true
      extra_train_tasks: 0
      train_sets: 8
      val_sets: 1
      test_sets: 2
      batch_envs: 16
    gripper_bc:
      steps: 300
      batch_tasks: 4
      target_steps: 5
      lr: 0.0005
      seeds: &id006
      - 0
      snapshots: 2
      log_every: 25
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: &id007
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        keypoints: 16
        subsample_length: 20
    gripper_mil:
      steps: 300
      batch_tasks: 4
      target_steps: 5
      lr: 0.0005
      seeds: *id006
      snapshots: 2
      log_every: 25
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: *id007
        keypoints: 16
        subsample_length: 20
        demo_embedding: temporal_conv
    gripper_wtl_trial:
      steps: 300
      batch_tasks: 4
      target_steps: 5
      lr: 0.0005
      seeds: *id006
      snapshots: 2
      log_every: 25
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: *id007
        keypoints: 16
        subsample_length: 20
        demo_embedding: temporal_conv
    gripper_trials:
      trials_per_task: 1
      batch_envs: 16
    gripper_wtl:
      steps: 300
      batch_tasks: 4
      target_steps: 5
      lr: 0.0005
      seeds: *id006
      snapshots: 2
      log_every: 25
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: *id007
        keypoints: 16
        subsample_length: 20
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
    gripper_rollouts:
      curve_tasks: 8
      batch_envs: 16
      deps:
        mil_maml: null
  vision_paper:
    gripper_demos:
      images: true
      extra_train_tasks: 0
      batch_envs: 32
    gripper_bc:
      steps: 60000
      batch_tasks: 8
      target_steps: 40
      lr: 0.0005
      seeds: &id008
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 1000
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: &id009
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
    gripper_mil:
      steps: 60000
      batch_tasks: 8
      target_steps: 40
      lr: 0.0005
      seeds: *id008
      snapshots: 10
      log_every: 1000
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: *id009
        demo_embedding: temporal_conv
    gripper_wtl_trial:
      steps: 60000
      batch_tasks: 8
      target_steps: 40
      lr: 0.0005
      seeds: *id008
      snapshots: 10
      log_every: 1000
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: *id009
        demo_embedding: temporal_conv
    gripper_trials:
      trials_per_task: 1
      batch_envs: 32
    gripper_wtl:
      steps: 60000
      batch_tasks: 8
      target_steps: 40
      lr: 0.0005
      seeds: *id008
      snapshots: 10
      log_every: 1000
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: *id009
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
    gripper_rollouts:
      batch_envs: 40
      deps:
        mil_maml: null
  paper:
    reacher_demos:
      n_train_tasks: 10000
      n_val_tasks: 100
      n_test_tasks: 1000
      batch_envs: 128
    reacher_bc:
      steps: 50000
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 500
    reacher_mil:
      steps: 50000
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 500
    reacher_mil_maml:
      steps: 50000
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 500
    reacher_wtl_trial:
      steps: 50000
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 500
    reacher_wtl:
      steps: 50000
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 500
    reacher_rollouts:
      curve_tasks: 50
    gripper_demos:
      extra_train_tasks: 0
    gripper_bc: &id010
      steps: 500000
      batch_tasks: 8
      target_steps: 40
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 5000
    gripper_mil: *id010
    gripper_mil_maml: *id010
    gripper_wtl_trial: *id010
    gripper_trials:
      trials_per_task: 1
    gripper_wtl: *id010
    gripper_sac_finetune:
      n_tasks: 40
      agents_per_task: 4
      budgets:
      - 0
      - 1
      - 10
      - 100
      - 300
      - 1000
      - 1500
      - 2000
      - 2500
      - 3000
    reacher_rollouts__reacher_bc_lr0.001:
      curve_tasks: 50
    reacher_rollouts__reacher_bc_lr0.00316:
      curve_tasks: 50
    reacher_bc__reacher_bc_lr0.00316:
      steps: 50000
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 500
    reacher_rollouts__reacher_bc_lr0.01:
      curve_tasks: 50
    reacher_bc__reacher_bc_lr0.01:
      steps: 50000
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 500
    reacher_rollouts__reacher_mil_lr0.001:
      curve_tasks: 50
    reacher_rollouts__reacher_mil_lr0.00316:
      curve_tasks: 50
    reacher_mil__reacher_mil_lr0.00316:
      steps: 50000
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 500
    reacher_rollouts__reacher_mil_lr0.01:
      curve_tasks: 50
    reacher_mil__reacher_mil_lr0.01:
      steps: 50000
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 500
    reacher_rollouts__reacher_wtl_trial_lr0.001:
      curve_tasks: 50
    reacher_rollouts__reacher_wtl_trial_lr0.00316:
      curve_tasks: 50
    reacher_wtl_trial__reacher_wtl_trial_lr0.00316:
      steps: 50000
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 500
    reacher_rollouts__reacher_wtl_trial_lr0.01:
      curve_tasks: 50
    reacher_wtl_trial__reacher_wtl_trial_lr0.01:
      steps: 50000
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 500
    reacher_rollouts__reacher_mil_maml_lr0.001:
      curve_tasks: 50
    reacher_rollouts__reacher_mil_maml_lr0.00316:
      curve_tasks: 50
    reacher_mil_maml__reacher_mil_maml_lr0.00316:
      steps: 50000
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 500
    reacher_rollouts__reacher_mil_maml_lr0.01:
      curve_tasks: 50
    reacher_mil_maml__reacher_mil_maml_lr0.01:
      steps: 50000
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 10
      log_every: 500
