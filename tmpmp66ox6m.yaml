default_targets:
- reacher_eval
- gripper_eval
stages:
  reacher_demos:
    fn: reacher_demos
    expected_s: 140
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
    expected_s: 390
    description: behaviour cloning, conditioned on nothing
    deps:
      demos: reacher_demos
    params:
      policy: bc
      steps: 14000
      batch_tasks: 100
      lr: 0.001
      lr_schedule: cosine
      seeds: &id001
      - 0
      - 1
      snapshots: 6
  reacher_mil:
    fn: train_policy
    expected_s: 210
    description: meta-imitation, conditioned on one demo (the demo's last state)
    deps:
      demos: reacher_demos
    params:
      policy: mil
      steps: 7000
      batch_tasks: 100
      lr: 0.00316
      lr_schedule: cosine
      seeds: *id001
      snapshots: 6
  reacher_mil_maml:
    fn: train_policy
    expected_s: 950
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
      policy_config:
        inner_lr: 0.1
        loss_scale: 10.0
  reacher_wtl_trial:
    fn: train_policy
    expected_s: 230
    description: WTL Phase I policy pi_I (Gaussian; its trials explore)
    deps:
      demos: reacher_demos
    params:
      policy: wtl_trial
      steps: 7000
      batch_tasks: 100
      lr: 0.00316
      lr_schedule: cosine
      seeds: *id001
      snapshots: 6
  reacher_trials:
    fn: collect_trials
    expected_s: 430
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
    expected_s: 560
    description: WTL Phase II policy pi_II, conditioned on the demo, the trial and
      its rewards
    deps:
      demos: reacher_demos
      trials: reacher_trials
    params:
      policy: wtl
      steps: 7000
      batch_tasks: 100
      lr: 0.00316
      lr_schedule: cosine
      seeds: *id001
      snapshots: 6
  reacher_rollouts:
    fn: meta_test_rollouts
    expected_s: 70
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
    expected_s: 5
    description: results from the rollouts (bootstrap intervals, paired differences),
      Figure 4
    deps:
      rollouts: reacher_rollouts
  gripper_demos:
    fn: gripper_demos
    expected_s: 180
    description: scripted demonstrations on the gripper suite, the 768 tasks and extra
      meta-train tasks
    params:
      demos_per_task: 2
      extra_train_tasks: 3
      seed: 0
  gripper_bc:
    fn: train_policy
    expected_s: 830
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
      - 3
      - 4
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
    expected_s: 3300
    description: meta-imitation on the gripper suite, a temporal-conv embedding of
      one demo
    deps:
      demos: gripper_demos
    params:
      policy: mil
      steps: 16000
      batch_tasks: 64
      target_steps: 10
      lr: 0.00316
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
    expected_s: 2700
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
    expected_s: 1750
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
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        demo_embedding: temporal_conv
  gripper_trials:
    fn: collect_trials
    expected_s: 3900
    description: pi_I's trials on every gripper meta-train task, per task and pi_I
      seed
    deps:
      demos: gripper_demos
      trial_policy: gripper_wtl_trial
    params:
      trials_per_task: 4
      batch_envs: 64
      conditioning_demo: first
      seed: 0
  gripper_wtl:
    fn: train_retrial
    expected_s: 1110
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
        trial_embedding: temporal_conv
        use_trial_success: true
  gripper_rollouts:
    fn: meta_test_rollouts
    expected_s: 240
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
    expected_s: 10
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
      critic_warmup_trials: 10
      seed: 0
  gripper_bc_sac:
    fn: score_bc_sac
    description: BC + SAC's success per trial budget against WTL's one trial (Table
      1, Fig. 9)
    deps:
      finetune: gripper_sac_finetune
      rollouts: gripper_rollouts
  gripper_keypoint_encoder:
    fn: train_keypoint_encoder
    description: a spatial autoencoder on the meta-train demos' frames (2-D keypoints)
    deps:
      demos: gripper_demos
  gripper_keypoint_demos:
    fn: encode_keypoints
    description: the gripper demos with their frames as keypoints (observation.keypoints)
    deps:
      episodes: gripper_demos
      encoder: gripper_keypoint_encoder
  metaworld_demos:
    fn: metaworld_demos
    description: Meta-World's scripted experts on its benchmark's tasks, 2 demos per
      task
    params:
      benchmark: ML10
      train_goals: 40
      val_goals: 10
      test_goals: 50
  metaworld_bc:
    fn: train_policy
    description: behaviour cloning on Meta-World, conditioned on nothing
    deps:
      demos: metaworld_demos
    params:
      policy: bc
      steps: 8000
      batch_tasks: 64
      target_steps: 10
      lr: 0.001
      lr_schedule: cosine
      seeds: &id005
      - 0
      - 1
      - 2
      snapshots: 4
      log_every: 500
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims: &id006
        - 256
        - 256
        layer_norm: true
  metaworld_mil:
    fn: train_policy
    description: meta-imitation on Meta-World, a temporal-conv embedding of one demo
    deps:
      demos: metaworld_demos
    params:
      policy: mil
      steps: 8000
      batch_tasks: 64
      target_steps: 10
      lr: 0.001
      lr_schedule: cosine
      seeds: *id005
      snapshots: 4
      log_every: 500
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims: *id006
        layer_norm: true
        demo_embedding: temporal_conv
  metaworld_wtl_trial:
    fn: train_policy
    description: WTL Phase I policy pi_I on Meta-World (MIL that samples its MDN)
    deps:
      demos: metaworld_demos
    params:
      policy: wtl_trial
      steps: 8000
      batch_tasks: 64
      target_steps: 10
      lr: 0.001
      lr_schedule: cosine
      seeds: *id005
      snapshots: 4
      log_every: 500
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims: *id006
        layer_norm: true
        demo_embedding: temporal_conv
  metaworld_trials:
    fn: collect_trials
    description: pi_I's trials on every Meta-World meta-train task, per task and pi_I
      seed
    deps:
      demos: metaworld_demos
      trial_policy: metaworld_wtl_trial
    params:
      trials_per_task: 2
      batch_envs: 32
      conditioning_demo: any
      seed: 0
  metaworld_wtl:
    fn: train_retrial
    description: WTL Phase II policy pi_II on Meta-World (demo, trial and its rewards)
    deps:
      demos: metaworld_demos
      trials: metaworld_trials
    params:
      policy: wtl
      steps: 8000
      batch_tasks: 64
      target_steps: 10
      lr: 0.001
      lr_schedule: cosine
      seeds: *id005
      snapshots: 4
      log_every: 500
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims: *id006
        layer_norm: true
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
  metaworld_rollouts:
    fn: meta_test_rollouts
    description: meta-test protocol (Alg. 2) on Meta-World's held-out tasks
    deps:
      demos: metaworld_demos
      bc: metaworld_bc
      mil: metaworld_mil
      wtl_trial: metaworld_wtl_trial
      wtl: metaworld_wtl
    params:
      split: meta_test
      curve_tasks: 20
      batch_envs: 32
      seed: 0
  metaworld_eval:
    fn: score_meta_test
    description: results per Meta-World environment, paired differences
    deps:
      rollouts: metaworld_rollouts
  gripper_rollouts__base:
    fn: meta_test_rollouts
    expected_s: 240
    description: meta-test protocol (Alg. 2) on the 40 held-out gripper tasks, and
      the snapshots
    deps:
      demos: gripper_keypoint_demos
      mil: gripper_mil
      wtl_trial: gripper_wtl_trial
      wtl: gripper_wtl
    params:
      split: meta_val
      curve_tasks: 40
      batch_envs: 40
      seed: 0
  gripper_eval__base:
    fn: score_meta_test
    expected_s: 10
    description: results per family, paired differences, outcome matrix, Figures 4
      and 6
    deps:
      rollouts: gripper_rollouts__base
    params:
      summary_recording: false
  gripper_rollouts__extra3:
    fn: meta_test_rollouts
    expected_s: 240
    description: meta-test protocol (Alg. 2) on the 40 held-out gripper tasks, and
      the snapshots
    deps:
      demos: gripper_keypoint_demos__extra3
      mil: gripper_mil__extra3
      wtl_trial: gripper_wtl_trial__extra3
      wtl: gripper_wtl__extra3
    params:
      split: meta_val
      curve_tasks: 40
      batch_envs: 40
      seed: 0
  gripper_eval__extra3:
    fn: score_meta_test
    expected_s: 10
    description: results per family, paired differences, outcome matrix, Figures 4
      and 6
    deps:
      rollouts: gripper_rollouts__extra3
    params:
      summary_recording: false
  gripper_demos__extra3:
    fn: gripper_demos
    expected_s: 180
    description: scripted demonstrations on the gripper suite, the 768 tasks and extra
      meta-train tasks
    params:
      demos_per_task: 2
      extra_train_tasks: 3
      seed: 0
    deps: {}
  gripper_keypoint_encoder__extra3:
    fn: train_keypoint_encoder
    description: a spatial autoencoder on the meta-train demos' frames (2-D keypoints)
    deps:
      demos: gripper_demos__extra3
    params: {}
  gripper_keypoint_demos__extra3:
    fn: encode_keypoints
    description: the gripper demos with their frames as keypoints (observation.keypoints)
    deps:
      episodes: gripper_demos__extra3
      encoder: gripper_keypoint_encoder__extra3
    params: {}
  gripper_mil__extra3:
    fn: train_policy
    expected_s: 3300
    description: meta-imitation on the gripper suite, a temporal-conv embedding of
      one demo
    deps:
      demos: gripper_keypoint_demos__extra3
    params:
      policy: mil
      steps: 16000
      batch_tasks: 64
      target_steps: 10
      lr: 0.00316
      lr_schedule: cosine
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 4
      log_every: 500
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        demo_embedding: temporal_conv
  gripper_wtl_trial__extra3:
    fn: train_policy
    expected_s: 1750
    description: WTL Phase I policy pi_I on the gripper suite (MIL that samples its
      MDN)
    deps:
      demos: gripper_keypoint_demos__extra3
    params:
      policy: wtl_trial
      steps: 8000
      batch_tasks: 64
      target_steps: 10
      lr: 0.001
      lr_schedule: cosine
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 4
      log_every: 500
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        demo_embedding: temporal_conv
  gripper_trials__extra3:
    fn: collect_trials
    expected_s: 3900
    description: pi_I's trials on every gripper meta-train task, per task and pi_I
      seed
    deps:
      demos: gripper_keypoint_demos__extra3
      trial_policy: gripper_wtl_trial__extra3
    params:
      trials_per_task: 4
      batch_envs: 64
      conditioning_demo: first
      seed: 0
  gripper_wtl__extra3:
    fn: train_retrial
    expected_s: 1110
    description: WTL Phase II policy pi_II on the gripper suite (demo, trial and its
      rewards)
    deps:
      demos: gripper_keypoint_demos__extra3
      trials: gripper_trials__extra3
    params:
      policy: wtl
      steps: 8000
      batch_tasks: 64
      target_steps: 10
      lr: 0.001
      lr_schedule: cosine
      seeds:
      - 0
      - 1
      - 2
      - 3
      - 4
      snapshots: 4
      log_every: 500
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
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
    gripper_bc: &id007
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    gripper_mil: *id007
    gripper_mil_maml: *id007
    gripper_wtl_trial: *id007
    gripper_trials:
      trials_per_task: 1
      batch_envs: 16
    gripper_wtl: *id007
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
    metaworld_demos:
      benchmark: ML1:reach-v3
      train_goals: 2
      val_goals: 1
      test_goals: 1
      hands_per_goal: 2
      batch_envs: 4
    metaworld_bc: &id008
      steps: 20
      batch_tasks: 4
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    metaworld_mil: *id008
    metaworld_wtl_trial: *id008
    metaworld_trials:
      trials_per_task: 1
      batch_envs: 4
    metaworld_wtl: *id008
    metaworld_rollouts:
      curve_tasks: 2
      batch_envs: 4
    gripper_rollouts__base:
      curve_tasks: 4
      batch_envs: 8
    gripper_rollouts__extra3:
      curve_tasks: 4
      batch_envs: 8
    gripper_demos__extra3:
      extra_train_tasks: 3
      train_sets: 2
      val_sets: 1
      test_sets: 1
      batch_envs: 8
    gripper_mil__extra3:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    gripper_wtl_trial__extra3:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
    gripper_trials__extra3:
      trials_per_task: 1
      batch_envs: 16
    gripper_wtl__extra3:
      steps: 20
      batch_tasks: 8
      seeds:
      - 0
      - 1
      snapshots: 2
      log_every: 5
  metaworld:
    metaworld_demos:
      train_goals: 20
      val_goals: 5
      test_goals: 10
    metaworld_bc: &id009
      seeds:
      - 0
      - 1
    metaworld_mil: *id009
    metaworld_wtl_trial: *id009
    metaworld_wtl: *id009
  metaworld_ml1:
    metaworld_demos:
      benchmark: ML1:reach-v3
      train_goals: 40
      val_goals: 10
      test_goals: 20
      hands_per_goal: 8
    metaworld_bc: *id009
    metaworld_mil: *id009
    metaworld_wtl_trial: *id009
    metaworld_wtl: *id009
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
      seeds: &id010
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
        state_dims: &id011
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
      seeds: *id010
      snapshots: 2
      log_every: 25
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: *id011
        keypoints: 16
        subsample_length: 20
        demo_embedding: temporal_conv
    gripper_wtl_trial:
      steps: 300
      batch_tasks: 4
      target_steps: 5
      lr: 0.0005
      seeds: *id010
      snapshots: 2
      log_every: 25
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: *id011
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
      seeds: *id010
      snapshots: 2
      log_every: 25
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: *id011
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
    gripper_rollouts__base:
      curve_tasks: 8
      batch_envs: 16
      deps: {}
    gripper_rollouts__extra3:
      curve_tasks: 8
      batch_envs: 16
      deps: {}
    gripper_demos__extra3:
      images: true
      extra_train_tasks: 3
      train_sets: 8
      val_sets: 1
      test_sets: 2
      batch_envs: 16
    gripper_mil__extra3:
      steps: 300
      batch_tasks: 4
      target_steps: 5
      lr: 0.0005
      seeds:
      - 0
      snapshots: 2
      log_every: 25
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        image_key: observation.images.scene
        state_dims:
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        keypoints: 16
        subsample_length: 20
        demo_embedding: temporal_conv
    gripper_wtl_trial__extra3:
      steps: 300
      batch_tasks: 4
      target_steps: 5
      lr: 0.0005
      seeds:
      - 0
      snapshots: 2
      log_every: 25
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        image_key: observation.images.scene
        state_dims:
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        keypoints: 16
        subsample_length: 20
        demo_embedding: temporal_conv
    gripper_trials__extra3:
      trials_per_task: 1
      batch_envs: 16
    gripper_wtl__extra3:
      steps: 300
      batch_tasks: 4
      target_steps: 5
      lr: 0.0005
      seeds:
      - 0
      snapshots: 2
      log_every: 25
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        image_key: observation.images.scene
        state_dims:
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        keypoints: 16
        subsample_length: 20
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
  vision_cpu:
    gripper_demos: &id022
      images: true
      extra_train_tasks: 0
      batch_envs: 32
    gripper_keypoint_encoder:
      keypoints: 16
      steps: 2000
      pose_weight: 1.0
    gripper_bc:
      seeds: &id012
      - 0
      - 1
      deps: &id013
        demos: gripper_keypoint_demos
      policy_config: &id015
        head: mdn
        mdn_components: 10
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        state_dims: &id014
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        - 25
        - 26
        - 27
        - 28
        - 29
        - 30
        - 31
        - 32
        - 33
        - 34
        - 35
        - 36
        - 37
        - 38
        - 39
        - 40
        - 41
        - 42
        - 43
        - 44
        - 45
        - 46
        - 47
        - 48
        - 49
        - 50
        - 51
        - 52
        - 53
        - 54
        - 55
        - 56
    gripper_mil:
      seeds: *id012
      deps: *id013
      policy_config: &id016
        head: mdn
        mdn_components: 10
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        state_dims: *id014
        demo_embedding: temporal_conv
      steps: 8000
    gripper_wtl_trial:
      seeds: *id012
      deps: *id013
      policy_config: &id017
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        state_dims: *id014
        demo_embedding: temporal_conv
    gripper_trials:
      trials_per_task: 2
      batch_envs: 32
      deps: &id018
        demos: gripper_keypoint_demos
    gripper_wtl:
      seeds: *id012
      deps: &id019
        demos: gripper_keypoint_demos
      policy_config: &id020
        head: mdn
        mdn_components: 10
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        state_dims: *id014
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
    gripper_rollouts:
      batch_envs: 40
      curve_tasks: 8
      deps: &id021
        demos: gripper_keypoint_demos
        mil_maml: null
    gripper_rollouts__base:
      batch_envs: 40
      curve_tasks: 8
      deps:
        demos: gripper_keypoint_demos
    gripper_rollouts__extra3:
      batch_envs: 40
      curve_tasks: 8
      deps:
        demos: gripper_keypoint_demos__extra3
    gripper_demos__extra3:
      images: true
      extra_train_tasks: 3
      batch_envs: 32
    gripper_keypoint_encoder__extra3:
      keypoints: 16
      steps: 2000
      pose_weight: 1.0
    gripper_mil__extra3:
      seeds:
      - 0
      - 1
      deps:
        demos: gripper_keypoint_demos__extra3
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        state_dims:
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        - 25
        - 26
        - 27
        - 28
        - 29
        - 30
        - 31
        - 32
        - 33
        - 34
        - 35
        - 36
        - 37
        - 38
        - 39
        - 40
        - 41
        - 42
        - 43
        - 44
        - 45
        - 46
        - 47
        - 48
        - 49
        - 50
        - 51
        - 52
        - 53
        - 54
        - 55
        - 56
        demo_embedding: temporal_conv
      steps: 8000
    gripper_wtl_trial__extra3:
      seeds:
      - 0
      - 1
      deps:
        demos: gripper_keypoint_demos__extra3
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        state_dims:
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        - 25
        - 26
        - 27
        - 28
        - 29
        - 30
        - 31
        - 32
        - 33
        - 34
        - 35
        - 36
        - 37
        - 38
        - 39
        - 40
        - 41
        - 42
        - 43
        - 44
        - 45
        - 46
        - 47
        - 48
        - 49
        - 50
        - 51
        - 52
        - 53
        - 54
        - 55
        - 56
        demo_embedding: temporal_conv
    gripper_trials__extra3:
      trials_per_task: 2
      batch_envs: 32
      deps:
        demos: gripper_keypoint_demos__extra3
    gripper_wtl__extra3:
      seeds:
      - 0
      - 1
      deps:
        demos: gripper_keypoint_demos__extra3
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        state_dims:
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        - 25
        - 26
        - 27
        - 28
        - 29
        - 30
        - 31
        - 32
        - 33
        - 34
        - 35
        - 36
        - 37
        - 38
        - 39
        - 40
        - 41
        - 42
        - 43
        - 44
        - 45
        - 46
        - 47
        - 48
        - 49
        - 50
        - 51
        - 52
        - 53
        - 54
        - 55
        - 56
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
  vision_cpu_reseed:
    gripper_demos:
      images: true
      extra_train_tasks: 0
      batch_envs: 32
      seed: 1
    gripper_keypoint_encoder:
      keypoints: 16
      steps: 2000
      pose_weight: 1.0
      seed: 1
    gripper_bc:
      seeds:
      - 2
      - 3
      deps: *id013
      policy_config: *id015
    gripper_mil:
      seeds:
      - 2
      - 3
      deps: *id013
      policy_config: *id016
      steps: 8000
    gripper_wtl_trial:
      seeds:
      - 2
      - 3
      deps: *id013
      policy_config: *id017
    gripper_trials:
      trials_per_task: 2
      batch_envs: 32
      deps: *id018
      seed: 1
    gripper_wtl:
      seeds:
      - 2
      - 3
      deps: *id019
      policy_config: *id020
    gripper_rollouts:
      batch_envs: 40
      curve_tasks: 8
      deps: *id021
      seed: 1
    gripper_eval:
      seed: 1
    gripper_rollouts__base:
      batch_envs: 40
      curve_tasks: 8
      deps:
        demos: gripper_keypoint_demos
      seed: 1
    gripper_eval__base:
      seed: 1
    gripper_rollouts__extra3:
      batch_envs: 40
      curve_tasks: 8
      deps:
        demos: gripper_keypoint_demos__extra3
      seed: 1
    gripper_eval__extra3:
      seed: 1
    gripper_demos__extra3:
      images: true
      extra_train_tasks: 3
      batch_envs: 32
      seed: 1
    gripper_keypoint_encoder__extra3:
      keypoints: 16
      steps: 2000
      pose_weight: 1.0
      seed: 1
    gripper_mil__extra3:
      seeds:
      - 2
      - 3
      deps:
        demos: gripper_keypoint_demos__extra3
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        state_dims:
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        - 25
        - 26
        - 27
        - 28
        - 29
        - 30
        - 31
        - 32
        - 33
        - 34
        - 35
        - 36
        - 37
        - 38
        - 39
        - 40
        - 41
        - 42
        - 43
        - 44
        - 45
        - 46
        - 47
        - 48
        - 49
        - 50
        - 51
        - 52
        - 53
        - 54
        - 55
        - 56
        demo_embedding: temporal_conv
      steps: 8000
    gripper_wtl_trial__extra3:
      seeds:
      - 2
      - 3
      deps:
        demos: gripper_keypoint_demos__extra3
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        state_dims:
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        - 25
        - 26
        - 27
        - 28
        - 29
        - 30
        - 31
        - 32
        - 33
        - 34
        - 35
        - 36
        - 37
        - 38
        - 39
        - 40
        - 41
        - 42
        - 43
        - 44
        - 45
        - 46
        - 47
        - 48
        - 49
        - 50
        - 51
        - 52
        - 53
        - 54
        - 55
        - 56
        demo_embedding: temporal_conv
    gripper_trials__extra3:
      trials_per_task: 2
      batch_envs: 32
      deps:
        demos: gripper_keypoint_demos__extra3
      seed: 1
    gripper_wtl__extra3:
      seeds:
      - 2
      - 3
      deps:
        demos: gripper_keypoint_demos__extra3
      policy_config:
        head: mdn
        mdn_components: 10
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        state_dims:
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        - 25
        - 26
        - 27
        - 28
        - 29
        - 30
        - 31
        - 32
        - 33
        - 34
        - 35
        - 36
        - 37
        - 38
        - 39
        - 40
        - 41
        - 42
        - 43
        - 44
        - 45
        - 46
        - 47
        - 48
        - 49
        - 50
        - 51
        - 52
        - 53
        - 54
        - 55
        - 56
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
  vision_paper:
    gripper_demos: *id022
    gripper_bc:
      steps: 60000
      batch_tasks: 8
      target_steps: 40
      lr: 0.0005
      seeds: &id023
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
        state_dims: &id024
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
      seeds: *id023
      snapshots: 10
      log_every: 1000
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: *id024
        demo_embedding: temporal_conv
    gripper_wtl_trial:
      steps: 60000
      batch_tasks: 8
      target_steps: 40
      lr: 0.0005
      seeds: *id023
      snapshots: 10
      log_every: 1000
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: *id024
        demo_embedding: temporal_conv
    gripper_trials:
      trials_per_task: 1
      batch_envs: 32
    gripper_wtl:
      steps: 60000
      batch_tasks: 8
      target_steps: 40
      lr: 0.0005
      seeds: *id023
      snapshots: 10
      log_every: 1000
      policy_config:
        head: mdn
        mdn_components: 20
        hidden_dims: *id003
        layer_norm: true
        relative_action_dims: *id004
        image_key: observation.images.scene
        state_dims: *id024
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
    gripper_rollouts:
      batch_envs: 40
      deps:
        mil_maml: null
    gripper_rollouts__base:
      batch_envs: 40
      deps: {}
    gripper_rollouts__extra3:
      batch_envs: 40
      deps: {}
    gripper_demos__extra3:
      images: true
      extra_train_tasks: 3
      batch_envs: 32
    gripper_mil__extra3:
      steps: 60000
      batch_tasks: 8
      target_steps: 40
      lr: 0.0005
      seeds:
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
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        image_key: observation.images.scene
        state_dims:
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        demo_embedding: temporal_conv
    gripper_wtl_trial__extra3:
      steps: 60000
      batch_tasks: 8
      target_steps: 40
      lr: 0.0005
      seeds:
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
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        image_key: observation.images.scene
        state_dims:
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        demo_embedding: temporal_conv
    gripper_trials__extra3:
      trials_per_task: 1
      batch_envs: 32
    gripper_wtl__extra3:
      steps: 60000
      batch_tasks: 8
      target_steps: 40
      lr: 0.0005
      seeds:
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
        hidden_dims:
        - 256
        - 256
        layer_norm: true
        relative_action_dims:
        - 0
        - 1
        - 2
        image_key: observation.images.scene
        state_dims:
        - 0
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
  reseed:
    reacher_demos:
      seed: 1
    reacher_bc: &id025
      seeds:
      - 2
      - 3
    reacher_mil: *id025
    reacher_mil_maml: *id025
    reacher_wtl_trial: *id025
    reacher_trials:
      seed: 1
    reacher_wtl: *id025
    reacher_rollouts:
      seed: 1
    reacher_eval:
      seed: 1
    gripper_demos:
      seed: 1
    gripper_bc: &id026
      seeds:
      - 5
      - 6
      - 7
      - 8
      - 9
    gripper_mil: *id026
    gripper_mil_maml: *id026
    gripper_wtl_trial: *id026
    gripper_trials:
      seed: 1
    gripper_wtl: *id026
    gripper_rollouts:
      seed: 1
    gripper_eval:
      seed: 1
    gripper_sac_finetune:
      seed: 1
      bc_seeds:
      - 5
    gripper_bc_sac:
      seed: 1
    gripper_rollouts__base:
      seed: 1
    gripper_eval__base:
      seed: 1
    gripper_rollouts__extra3:
      seed: 1
    gripper_eval__extra3:
      seed: 1
    gripper_demos__extra3:
      seed: 1
      extra_train_tasks: 3
    gripper_mil__extra3:
      seeds:
      - 5
      - 6
      - 7
      - 8
      - 9
    gripper_wtl_trial__extra3:
      seeds:
      - 5
      - 6
      - 7
      - 8
      - 9
    gripper_trials__extra3:
      seed: 1
    gripper_wtl__extra3:
      seeds:
      - 5
      - 6
      - 7
      - 8
      - 9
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
    gripper_bc: &id027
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
    gripper_mil: *id027
    gripper_mil_maml: *id027
    gripper_wtl_trial: *id027
    gripper_trials:
      trials_per_task: 1
    gripper_wtl: *id027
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
    gripper_demos__extra3:
      extra_train_tasks: 3
    gripper_mil__extra3:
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
    gripper_wtl_trial__extra3:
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
    gripper_trials__extra3:
      trials_per_task: 1
    gripper_wtl__extra3:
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
