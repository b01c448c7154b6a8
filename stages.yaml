# The Watch-Try-Learn pipeline as data. `wtl stages` lists it, `wtl run` runs what is out of
# date, `wtl status` says why. Params here are the default preset (the CPU main job on 2
# cores; docs/benchmarks.md: on a 2-core AMD EPYC the reacher 22 min and the gripper at
# its 5 seeds ~1 h 40 min under --executor ray); the presets below override them. A bare
# `wtl run` runs the default targets (and what they need); the BC + SAC comparison, ~35
# min more on 2 cores, runs with `wtl run gripper_bc_sac`.
default_targets: [reacher_eval, gripper_eval]
# expected_s: about how long a stage takes on 2 cores (docs/benchmarks.md), which orders the
# first run in a fresh --out; a stage's own durations there replace it. In no version.

stages:
  reacher_demos:
    fn: reacher_demos
    expected_s: 140
    description: expert demonstrations on the reacher, 2 per task, meta-train/val/test splits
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
    deps: {demos: reacher_demos}
    # every reacher policy trains alike: 7,000 steps of batch 100 tasks, cosine-decayed lr
    # (pi_II needs the steps: it reads the reversal from the trial only after a plateau of
    # about 2,000); each method's lr chosen on meta_val (docs/reacher.md). BC alone gains
    # from 14,000 steps on meta_val (-11.72 vs -12.11; MIL and pi_I lose): it gets them
    params:
      <<: &train
        policy: bc
        steps: 7000
        batch_tasks: 100
        lr: 0.001
        lr_schedule: cosine
        seeds: [0, 1]
        snapshots: 6
      steps: 14000

  reacher_mil:
    fn: train_policy
    expected_s: 210
    description: meta-imitation, conditioned on one demo (the demo's last state)
    deps: {demos: reacher_demos}
    params: {<<: *train, policy: mil, lr: 0.00316}

  reacher_mil_maml:
    fn: train_policy
    expected_s: 950
    description: gradient-based meta-imitation (MAML MIL), one inner BC step on the demo
    deps: {demos: reacher_demos}
    # inner step and loss multiplier chosen on meta_val (docs/meta_val/reacher_sweep2.json)
    params: {<<: *train, policy: mil_maml, policy_config: {inner_lr: 0.1, loss_scale: 10.0}}

  reacher_wtl_trial:
    fn: train_policy
    expected_s: 230
    description: WTL Phase I policy pi_I (Gaussian; its trials explore)
    deps: {demos: reacher_demos}
    params: {<<: *train, policy: wtl_trial, lr: 0.00316}

  reacher_trials:
    fn: collect_trials
    expected_s: 430
    description: pi_I's trials on every meta-train task, one per task and pi_I seed
    deps: {demos: reacher_demos, trial_policy: reacher_wtl_trial}
    params:
      trials_per_task: 2    # the paper uses 1; 2 halves pi_II's over-fitting to its trials here
      conditioning_demo: any  # the reacher's demos are exchangeable: both pairings per task
      seed: 0

  reacher_wtl:
    fn: train_retrial
    expected_s: 560
    description: WTL Phase II policy pi_II, conditioned on the demo, the trial and its rewards
    deps: {demos: reacher_demos, trials: reacher_trials}
    params: {<<: *train, policy: wtl, lr: 0.00316}

  reacher_rollouts:
    fn: meta_test_rollouts
    expected_s: 70
    description: meta-test protocol (Alg. 2) on held-out tasks, and the learning-curve snapshots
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
    description: results from the rollouts (bootstrap intervals, paired differences), Figure 4
    deps: {rollouts: reacher_rollouts}

  gripper_demos:
    fn: gripper_demos
    expected_s: 180
    description: scripted demonstrations on the gripper suite, the 768 tasks and extra meta-train tasks
    params: &gripper_demos_params
      demos_per_task: 2
      # 3 more meta-train tasks per (set, family, type), both demo slots shown: without them
      # a policy can memorise each training set's task type instead of reading the trial
      extra_train_tasks: 3
      seed: 0

  # The same demos with DART (Laskey et al. 2017): the meta-train demos execute 5 mm of
  # Gaussian noise on the commanded hand position and record the expert's own commands; the
  # held-out demos every method is conditioned on are gripper_demos' episodes, state for
  # state. Chosen per method on meta_val (docs/gripper_results.md): MIL (+0.032) and MAML
  # MIL (+0.075) train on these; BC loses (-0.010) and WTL ties, so BC, pi_I and pi_II keep
  # gripper_demos
  gripper_demos_dart:
    fn: gripper_demos
    expected_s: 220
    description: the gripper demos, the meta-train ones recorded while executing noise (DART)
    params: {<<: *gripper_demos_params, executed_noise: 0.005}

  # The same tasks with 4 demos each instead of the paper's 2 (demos 0 and 1 are
  # gripper_demos' episodes, state for state; demos 2 and 3 more swapped-layout ones): pi_II
  # imitates 3 demos per (demo, trial) pair instead of 1, pi_I has 12 ordered demo pairs per
  # task instead of 2. Offered to every method at once on meta_val (stop 63,
  # docs/meta_val/gripper_demos4.json): WTL 0.856 against 0.793, pi_I 0.510 against 0.479,
  # so pi_I, the trials and pi_II train on these; MIL 0.497 against 0.551, MAML MIL 0.316
  # against 0.336, BC 0.106 against 0.121, so they keep 2 demos per task
  gripper_demos_4_per_task:
    fn: gripper_demos
    expected_s: 300
    description: the gripper demos, 4 per task (the paper's 2 and 2 more in the swapped layout)
    params: {<<: *gripper_demos_params, demos_per_task: 4}

  # The gripper suite with state observations (paper section 4.2): the paper's architecture
  # (MDN head, temporal-conv embeddings of 40 subsampled steps, LayerNorm actor) as policy
  # configuration. Hyperparameters chosen on meta_val (docs/gripper_results.md).
  gripper_bc:
    fn: train_policy
    expected_s: 830
    description: behaviour cloning on the gripper suite, conditioned on nothing
    deps: {demos: gripper_demos}
    params: &gripper_train
      policy: bc
      steps: 8000   # BC at 16,000 on meta_val: 0.113 against 0.121 (gripper_bc_steps16k.json)
      batch_tasks: 64
      target_steps: 10    # imitation steps per target demo: 4x cheaper steps, same tasks
      lr: 0.001
      lr_schedule: cosine
      # the paper's 5 (appendix C.2): with 3 the seed level of the bootstrap, 3 draws with
      # replacement, dominated every interval (per seed WTL 0.725 / 0.625 / 0.525 at 84bda32)
      seeds: [0, 1, 2, 3, 4]
      snapshots: 4
      log_every: 500
      policy_config: &gripper_policy
        head: mdn
        mdn_components: 10
        hidden_dims: [256, 256]
        layer_norm: true
        relative_action_dims: [0, 1, 2]   # the commanded position as an offset from the hand

  gripper_mil:
    fn: train_policy
    expected_s: 3300
    description: meta-imitation on the gripper suite, a temporal-conv embedding of one demo
    deps: {demos: gripper_demos_dart}
    params:
      <<: *gripper_train
      policy: mil
      lr: 0.00316   # chosen on meta_val: 0.608 vs 0.558 at 1e-3 (docs/meta_val/gripper_sweep1.json)
      # chosen on meta_val (the best mean, as every setting): 0.550 against 0.500 at 8,000
      # (paired +0.050 [-0.090, +0.185]); pi_II at 16,000 lost 0.030, so it keeps 8,000
      # (docs/meta_val/gripper_steps16k.json)
      steps: 16000
      # 64-D demo embeddings (the paper's 32), pi_II's setting, tried for MIL at stop 54:
      # 0.511 against 0.469 (+0.042 [-0.040, +0.133];
      # docs/meta_val/gripper_mil_trial_emb64_retrial16k.json)
      policy_config: {<<: *gripper_policy, demo_embedding: temporal_conv, embedding_dim: 64}
      # the weights' moving average, pi_II's setting (below), tried for MIL at stop 57: 0.519
      # against 0.511 (+0.008 [-0.012, +0.030]; docs/meta_val/gripper_mil_ema.json)
      ema_decay: 0.999
      # DAgger (the expert's labels of MIL's own meta-train episodes, half of each batch),
      # tried with pi_II's at stop 59: 0.428 against 0.519 (-0.091 [-0.218, +0.036];
      # docs/meta_val/gripper_dagger.json, the .patch unmerged)

  gripper_mil_maml:
    fn: train_policy
    expected_s: 2700
    description: MAML MIL on the gripper suite, one inner BC step on the demo
    deps: {demos: gripper_demos_dart}   # DART chosen on meta_val: 0.336 against 0.261
    # the contextual policies' head (MDN, K and lr chosen on meta_val like theirs), 8,000 steps
    # (MIL's 16,000 not tried: a MAML step costs 3x);
    # a 2 x 100 actor and batch 32 tasks: a second-order step through the 2 x 256 net costs
    # 3x as much. Matched control, MIL at 2 x 100: 0.500 on meta_val (0.608 at 2 x 256);
    # inner lr 0.01 and loss x 1 kept: 0.267, against x 10 0.242, inner 0.1 + x 10 0.208
    # (docs/baselines.md)
    params:
      <<: *gripper_train
      policy: mil_maml
      batch_tasks: 32
      policy_config: {<<: *gripper_policy, hidden_dims: [100, 100]}

  gripper_wtl_trial:
    fn: train_policy
    expected_s: 1750
    description: WTL Phase I policy pi_I on the gripper suite (MIL that samples its MDN)
    deps: {demos: gripper_demos_4_per_task}   # chosen on meta_val (stop 63), see above
    params:
      <<: *gripper_train
      policy: wtl_trial
      # K 20 chosen on meta_val: pi_I 0.508 against 0.458 at K 10, and WTL from its trials
      # 0.758 against 0.725 (docs/meta_val/gripper_variants.json). MIL's 16,000 steps, chosen
      # on meta_val (stop 53): WTL from its trials 0.748 against 0.730 at 8,000 (paired
      # +0.018 [-0.038, +0.074]; pi_I itself 0.479 against 0.467;
      # docs/meta_val/gripper_trial_policy_steps16k.json). 32-D embeddings: at 64 (stop 54)
      # pi_I scored 0.529 against 0.479 but WTL from its trials 0.746 against 0.784
      # (-0.038 [-0.100, +0.028]; gripper_mil_trial_emb64_retrial16k.json)
      steps: 16000
      policy_config: {<<: *gripper_policy, demo_embedding: temporal_conv, mdn_components: 20}

  gripper_trials:
    fn: collect_trials
    expected_s: 3900
    description: pi_I's trials on every gripper meta-train task, per task and pi_I seed
    deps: {demos: gripper_demos_4_per_task, trial_policy: gripper_wtl_trial}
    params:
      # the paper uses 1; more give pi_II more (demo, trial) pairs per target demo. WTL on
      # meta_val: 0.675 (1) -> 0.725 (2) at older code; 0.725 (2) -> 0.800 (4) at this
      # protocol (docs/meta_val/gripper_variants.json)
      trials_per_task: 4
      batch_envs: 64
      conditioning_demo: first   # the original-layout demo, as at meta-test
      seed: 0

  gripper_wtl:
    fn: train_retrial
    expected_s: 1110
    description: WTL Phase II policy pi_II on the gripper suite (demo, trial and its rewards)
    deps: {demos: gripper_demos_4_per_task, trials: gripper_trials}
    params:
      <<: *gripper_train
      policy: wtl
      # chosen on meta_val at the protocol's code: WTL 0.742 at 1e-3, 0.725 at 3e-3, 0.433 at
      # 1e-2 (K 10; docs/meta_val/gripper_wtl_*.json); at stop 52 (5 runs) 0.730 against
      # 0.531 at 3.16e-4, and 10 imitation rows per target against 0.537 at 40 and 0.697 at
      # 5 (docs/meta_val/gripper_retrial_rows*.json); at stop 53 its 2 x 256 actor 0.748
      # against 0.723 at 2 x 512 and 0.725 at 3 x 256 (gripper_retrial_width_depth.json);
      # at stop 54 its 8,000 steps 0.784 against 0.773 at 16,000 (-0.011 [-0.067, +0.040];
      # gripper_mil_trial_emb64_retrial16k.json), from scratch against 0.688 from the 64-D
      # MIL's weights and batch 64 against 0.708 at 128 (gripper_retrial_warm64_batch128.json);
      # at stop 55 from scratch against 0.627 / 0.606 from MIL held a quarter / all of the run
      # while the trial's inputs learn (gripper_retrial_warm_held.json, its .patch unmerged);
      # at stop 56 against 0.779 with FiLM from the trial and 0.716 with the trial dropped
      # from 25% of rows (gripper_retrial_film_dropout.json, its .patch unmerged), and the
      # trial's convolution over its demo embedding against 0.706 over demo steps
      # (trial_conv_demo: steps; gripper_retrial_conv_steps.json); at stop 57 against 0.765
      # with AdamW's weight decay 0.1 (gripper_retrial_ema_wd.json) and against 0.758 with
      # MIL's demo embedding, frozen, and 0.772 with it beside its own
      # (gripper_retrial_{frozen,beside}_mil_demo.json, the .patch unmerged); at stop 58
      # against 0.783 / 0.769 with noise of 5 mm / 1 cm on the hand's position in the
      # imitation rows (gripper_retrial_state_noise.json, the .patch unmerged); at stop 59
      # against DAgger, half of each batch from the expert's labels of pi_II's own meta-train
      # episodes: 0.642; 0.587 with the fingers' label pi_II's own, 0.644 with a tolerant
      # labeller (gripper_dagger.json, the .patch unmerged); at stop 62, on the reseed
      # preset's meta_val, 0.748 against 0.302 / 0.303 with action chunks of 4 / 8 and
      # ACT's temporal ensemble and 0.277 / 0.251 with an auxiliary head on the next 4
      # actions at weight 1 / 0.05
      # (gripper_action_chunk.json, gripper_future_actions.json, the .patch unmerged)
      lr: 0.001
      # the checkpoints saved are the weights' moving average (decay 0.999 a step: about the
      # last 1,000 of 8,000 steps), chosen on meta_val at stop 57: WTL 0.793 against 0.784
      # (+0.009 [-0.012, +0.031]; docs/meta_val/gripper_retrial_ema_wd.json). Off (0) in the
      # presets below that train pi_II their own way (a short run keeps its first weights);
      # the smoke preset keeps it, so the tests run the default's path
      ema_decay: 0.999
      policy_config:
        <<: *gripper_policy
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
        # 64-D context embeddings (the paper's 32 elsewhere), chosen on meta_val at stop 53:
        # WTL 0.784 against 0.748 (+0.036 [-0.020, +0.095]; gripper_retrial_embedding64.json)
        embedding_dim: 64

  gripper_rollouts:
    fn: meta_test_rollouts
    expected_s: 240
    description: meta-test protocol (Alg. 2) on the 40 held-out gripper tasks, and the snapshots
    deps:
      demos: gripper_demos
      bc: gripper_bc
      mil: gripper_mil
      mil_maml: gripper_mil_maml
      wtl_trial: gripper_wtl_trial
      wtl: gripper_wtl
    params:
      split: meta_test
      # 5 runs of Algorithm 2 per task and seed, each in layouts of its own (the paper: 1;
      # repeat 0 is the 1-run protocol): a success is a coin flip per episode, and repeats
      # shrink that part of the interval for the rollouts' cost only (228 s against 65 s at
      # 1 run), every method alike (docs/protocol.md)
      repeats: 5
      curve_tasks: 40
      batch_envs: 40
      seed: 0

  gripper_eval:
    fn: score_meta_test
    expected_s: 10
    description: results per family, paired differences, outcome matrix, Figures 4 and 6
    deps: {rollouts: gripper_rollouts}
    params:
      summary_recording: true

  gripper_sac_finetune:
    fn: finetune_sac
    description: BC + SAC, RL fine-tuning of the BC policy per meta-test task, per trial budget
    deps: {demos: gripper_demos, bc: gripper_bc}
    # CPU-sized (~35 min on 2 cores): 8 meta-test tasks (2 per family), one agent each
    # from BC seed 0, up to 500 trials; the `paper` preset has the paper's scale
    params:
      n_tasks: 8
      budgets: [0, 1, 3, 10, 30, 100, 300, 500]
      bc_seeds: [0]
      agents_per_task: 1
      eval_episodes: 10
      # 10 trials in which only the critics learn before the actor moves: an untrained
      # critic took BC's 0.175 to 0 within 30 trials (docs/baselines.md); chosen a priori
      critic_warmup_trials: 10
      seed: 0

  gripper_bc_sac:
    fn: score_bc_sac
    description: BC + SAC's success per trial budget against WTL's one trial (Table 1, Fig. 9)
    deps: {finetune: gripper_sac_finetune, rollouts: gripper_rollouts}

  # The CPU vision path (`wtl run --preset vision_cpu gripper_eval`, docs/vision.md): a
  # keypoint encoder trained once on the meta-train frames, frozen; the datasets' frames as
  # keypoints; the state-space policies on [gripper state, keypoints]. Not a default target:
  # in the default preset the demos have no camera.
  gripper_keypoint_encoder:
    fn: train_keypoint_encoder
    description: a spatial autoencoder on the meta-train demos' frames (2-D keypoints)
    deps: {demos: gripper_demos}

  gripper_keypoint_demos:
    fn: encode_keypoints
    description: the gripper demos with their frames as keypoints (observation.keypoints)
    deps: {episodes: gripper_demos, encoder: gripper_keypoint_encoder}

  # pi_I from MIL's checkpoints, for presets whose pi_I has MIL's settings (the same
  # objective and network: the same weights), bound there in gripper_wtl_trial's place
  gripper_wtl_trial_of_mil:
    fn: sampling_policy
    description: WTL Phase I policy pi_I as MIL's checkpoints with sampled actions (not trained again)
    deps: {policy: gripper_mil}

  # Meta-World (docs/metaworld.md; not a default target): `wtl run --preset metaworld
  # metaworld_eval`. Its tasks and splits are Meta-World's (ML10: 10 train, 5 held-out
  # environments); the generic stages with the gripper's architecture as configuration.
  metaworld_demos:
    fn: metaworld_demos
    description: Meta-World's scripted experts on its benchmark's tasks, 2 demos per task
    params:
      benchmark: ML10
      train_goals: 40
      val_goals: 10
      test_goals: 50

  metaworld_bc:
    fn: train_policy
    description: behaviour cloning on Meta-World, conditioned on nothing
    deps: {demos: metaworld_demos}
    params: &metaworld_train
      policy: bc
      steps: 8000
      batch_tasks: 64
      target_steps: 10
      lr: 0.001
      lr_schedule: cosine
      seeds: [0, 1, 2]
      snapshots: 4
      log_every: 500
      policy_config: &metaworld_policy
        head: mdn
        mdn_components: 10
        hidden_dims: [256, 256]
        layer_norm: true

  metaworld_mil:
    fn: train_policy
    description: meta-imitation on Meta-World, a temporal-conv embedding of one demo
    deps: {demos: metaworld_demos}
    params:
      <<: *metaworld_train
      policy: mil
      policy_config: {<<: *metaworld_policy, demo_embedding: temporal_conv}

  metaworld_wtl_trial:
    fn: train_policy
    description: WTL Phase I policy pi_I on Meta-World (MIL that samples its MDN)
    deps: {demos: metaworld_demos}
    params:
      <<: *metaworld_train
      policy: wtl_trial
      policy_config: {<<: *metaworld_policy, demo_embedding: temporal_conv}

  metaworld_trials:
    fn: collect_trials
    description: pi_I's trials on every Meta-World meta-train task, per task and pi_I seed
    deps: {demos: metaworld_demos, trial_policy: metaworld_wtl_trial}
    params:
      trials_per_task: 2
      batch_envs: 32
      conditioning_demo: any
      seed: 0

  metaworld_wtl:
    fn: train_retrial
    description: WTL Phase II policy pi_II on Meta-World (demo, trial and its rewards)
    deps: {demos: metaworld_demos, trials: metaworld_trials}
    params:
      <<: *metaworld_train
      policy: wtl
      policy_config:
        <<: *metaworld_policy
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
    deps: {rollouts: metaworld_rollouts}

presets:
  default: {}
  smoke:     # seconds; what the tests use
    reacher_demos: {n_train_tasks: 16, n_val_tasks: 4, n_test_tasks: 8, batch_envs: 8}
    reacher_bc: {steps: 20, batch_tasks: 8, seeds: [0, 1], snapshots: 2, log_every: 5}
    reacher_mil: {steps: 20, batch_tasks: 8, seeds: [0, 1], snapshots: 2, log_every: 5}
    reacher_mil_maml: {steps: 20, batch_tasks: 8, seeds: [0, 1], snapshots: 2, log_every: 5}
    reacher_wtl_trial: {steps: 20, batch_tasks: 8, seeds: [0, 1], snapshots: 2, log_every: 5}
    reacher_trials: {batch_envs: 8}
    reacher_wtl: {steps: 20, batch_tasks: 8, seeds: [0, 1], snapshots: 2, log_every: 5}
    reacher_rollouts: {curve_tasks: 4, batch_envs: 8}
    gripper_demos: &gripper_smoke_demos {extra_train_tasks: 1, train_sets: 2, val_sets: 1, test_sets: 1, batch_envs: 8}
    gripper_demos_dart: *gripper_smoke_demos
    gripper_demos_4_per_task: *gripper_smoke_demos
    gripper_bc: &gripper_smoke {steps: 20, batch_tasks: 8, seeds: [0, 1], snapshots: 2, log_every: 5}
    gripper_mil: *gripper_smoke
    gripper_mil_maml: *gripper_smoke
    gripper_wtl_trial: *gripper_smoke
    gripper_trials: {trials_per_task: 1, batch_envs: 16}
    gripper_wtl: *gripper_smoke
    gripper_rollouts: {repeats: 1, curve_tasks: 4, batch_envs: 8}
    gripper_sac_finetune: {n_tasks: 2, budgets: [0, 2], eval_episodes: 2, batch_size: 32, workers: 1}
    metaworld_demos: {benchmark: "ML1:reach-v3", train_goals: 2, val_goals: 1, test_goals: 1, hands_per_goal: 2, batch_envs: 4}
    metaworld_bc: &metaworld_smoke {steps: 20, batch_tasks: 4, seeds: [0, 1], snapshots: 2, log_every: 5}
    metaworld_mil: *metaworld_smoke
    metaworld_wtl_trial: *metaworld_smoke
    metaworld_trials: {trials_per_task: 1, batch_envs: 4}
    metaworld_wtl: *metaworld_smoke
    metaworld_rollouts: {curve_tasks: 2, batch_envs: 4}
  # Meta-World ML10 sized for 2 cores (docs/metaworld.md): 20 + 5 goals per train
  # environment and 10 per test one (50 meta-test tasks), 2 seeds: 22 min here; every learned
  # policy scores 0 on its held-out environments at this size.
  metaworld:
    metaworld_demos: {train_goals: 20, val_goals: 5, test_goals: 10}
    metaworld_bc: &metaworld_cpu {seeds: [0, 1]}
    metaworld_mil: *metaworld_cpu
    metaworld_wtl_trial: *metaworld_cpu
    metaworld_wtl: *metaworld_cpu
  # Meta-World ML1 (goal variation of reach-v3, docs/metaworld.md): 40 + 10 train goals and
  # 20 test goals, each goal 8 tasks with hand axes of their own; 2 seeds: 21 min here
  metaworld_ml1:
    metaworld_demos:
      {benchmark: "ML1:reach-v3", train_goals: 40, val_goals: 10, test_goals: 20, hands_per_goal: 8}
    metaworld_bc: *metaworld_cpu
    metaworld_mil: *metaworld_cpu
    metaworld_wtl_trial: *metaworld_cpu
    metaworld_wtl: *metaworld_cpu
  # The gripper vision pipeline (`wtl run --preset vision gripper_eval`): the same stages,
  # the scene camera in every dataset, policies that see the 100x100 view and the 7-D gripper
  # state (spatial-softmax keypoints; separate vision nets for the actor and the embeddings).
  # CPU-sized: 8 training object sets, one seed, 300 steps (docs/gripper.md has the numbers).
  vision:
    gripper_demos: {images: true, extra_train_tasks: 0, train_sets: 8, val_sets: 1, test_sets: 2, batch_envs: 16}
    gripper_bc: &vision_train
      steps: 300
      batch_tasks: 4
      target_steps: 5
      lr: 0.0005          # the paper's vision lr
      seeds: [0]
      snapshots: 2
      log_every: 25
      policy_config: &vision_policy
        <<: *gripper_policy
        image_key: observation.images.scene
        state_dims: [0, 1, 2, 3, 4, 5, 6]
        mdn_components: 20
        keypoints: 16
        subsample_length: 20
    # MIL on the expert's demos: DART was chosen on the state-space meta_val, not here
    gripper_mil: {<<: *vision_train, ema_decay: 0, deps: {demos: gripper_demos}, policy_config: {<<: *vision_policy, demo_embedding: temporal_conv}}
    # pi_I, the trials and pi_II on the camera demos, 2 per task: the 4 per task were chosen
    # on the state-space meta_val, not here
    gripper_wtl_trial: {<<: *vision_train, deps: {demos: gripper_demos}, policy_config: {<<: *vision_policy, demo_embedding: temporal_conv}}
    gripper_trials: {trials_per_task: 1, batch_envs: 16, deps: {demos: gripper_demos}}
    gripper_wtl:
      <<: *vision_train
      ema_decay: 0
      deps: {demos: gripper_demos}
      policy_config:
        <<: *vision_policy
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
    # the MAML baseline is state-space only: not part of the vision evaluation
    gripper_rollouts: {repeats: 1, curve_tasks: 8, batch_envs: 16, deps: {mil_maml: null}}
  # Vision on 2 CPU cores (docs/vision.md): the 768 tasks' demos with the camera, a frozen
  # keypoint encoder, and the default preset's state-space policies on the 7 gripper values
  # and 16 keypoints (never the objects' true poses), 2 seeds, 2 trials per task
  vision_cpu:
    # the default preset's 3 extra meta-train tasks per (object set, family, type): without
    # them pi_I memorises each set's type and pi_II ignores its trial; chosen on meta_val
    # against none (docs/vision.md)
    gripper_demos: &camera_demos {images: true, extra_train_tasks: 3, batch_envs: 32}
    # the pose term, chosen on meta_val against the plain autoencoder (docs/vision.md)
    gripper_keypoint_encoder: &vision_cpu_encoder {keypoints: 16, steps: 2000, pose_weight: 1.0}
    gripper_bc: &keypoint_train
      seeds: [0, 1]
      deps: {demos: gripper_keypoint_demos}
      policy_config: &keypoint_policy
        <<: *gripper_policy
        # K 20 for every method: the Table 2 sweep on this preset's meta_val chose it for BC
        # (0.200 against 0.125 at K 10), MIL and pi_II; pi_I has the state-space meta_val's
        # (docs/meta_val/vision_cpu_bc_sweep.json, vision_cpu_table2_sweep.json)
        mdn_components: 20
        state_dims: &keypoint_dims [0, 1, 2, 3, 4, 5, 6, 25, 26, 27, 28, 29, 30, 31, 32, 33,
          34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47, 48, 49, 50, 51, 52, 53, 54,
          55, 56]
    gripper_mil: &keypoint_mil
      <<: *keypoint_train
      steps: 8000   # the state-space meta_val's 16,000 was not tried on keypoints
      # the paper's Table 2 sweep (K x lr) on this preset's meta_val, as pi_II's: 0.512
      # against 0.438 at lr 3.16e-3 K 10 (docs/meta_val/vision_cpu_table2_sweep.json)
      lr: 0.001
      ema_decay: 0
      policy_config: {<<: *keypoint_policy, demo_embedding: temporal_conv}
    # pi_I's settings here are MIL's, so its training made MIL's weights byte for byte:
    # trials and rollouts take pi_I from gripper_wtl_trial_of_mil (MIL's checkpoints,
    # sampled) and this stage is not run (`wtl run ... gripper_wtl_trial` trains it)
    gripper_wtl_trial: &keypoint_wtl_trial
      <<: *keypoint_train
      steps: 8000   # MIL's here (the default preset's pi_I has 16,000)
      policy_config: {<<: *keypoint_policy, demo_embedding: temporal_conv}
    # 2 trials per meta-train task (the paper: 1): the state-space meta_val's 1 -> 2 gain,
    # checked on this preset's meta_val against 1 (docs/vision.md)
    gripper_trials: &keypoint_trials
      trials_per_task: 2
      batch_envs: 32
      deps: {demos: gripper_keypoint_demos, trial_policy: gripper_wtl_trial_of_mil}
    gripper_wtl: &keypoint_wtl
      <<: *keypoint_train
      # seed s starts from pi_I's seed s (MIL's checkpoints; policies/contextual/warm_start),
      # at MIL's lr: on this preset's meta_val 0.580 against 0.562 from scratch at the swept
      # 3.16e-3 (warm at 3.16e-3: 0.568; docs/meta_val/vision_cpu_warm_start.json). The
      # sweep from scratch: 0.675 at 3.16e-3 against 0.525 at 1e-3 (vision_cpu_table2_sweep)
      deps: {demos: gripper_keypoint_demos, init: gripper_wtl_trial_of_mil}
      lr: 0.001
      ema_decay: 0
      policy_config:
        <<: *keypoint_policy
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
    # 5 runs of Algorithm 2 per task and seed, each in layouts of its own (the paper: 1): a
    # success is a coin flip per episode, and in the 4-seed run the per-seed WTL - MIL means
    # spread less than coin flips alone would, so repeats shrink most of the interval, at
    # the rollouts' cost only (docs/protocol.md)
    gripper_rollouts: &keypoint_rollouts
      repeats: 5
      batch_envs: 40
      curve_tasks: 8
      deps: {demos: gripper_keypoint_demos, mil_maml: null, wtl_trial: gripper_wtl_trial_of_mil}
  # vision_cpu with other seeds for every stream, as `reseed` for the default pipeline:
  # another draw of the tasks (meta-test included), demos, encoder, training seeds, trials,
  # meta-test layouts and bootstrap resamples
  vision_cpu_reseed:
    gripper_demos: {<<: *camera_demos, seed: 1}
    gripper_keypoint_encoder: {<<: *vision_cpu_encoder, seed: 1}
    gripper_bc: {<<: *keypoint_train, seeds: [2, 3]}
    gripper_mil: {<<: *keypoint_mil, seeds: [2, 3]}
    gripper_wtl_trial: {<<: *keypoint_wtl_trial, seeds: [2, 3]}
    gripper_trials: {<<: *keypoint_trials, seed: 1}
    gripper_wtl: {<<: *keypoint_wtl, seeds: [2, 3]}
    gripper_rollouts: {<<: *keypoint_rollouts, seed: 1}
    gripper_eval: {seed: 1}
  # vision_cpu with 4 training seeds instead of 2 (the paper: 5), every other setting the
  # preset's: the seed level is what widens its paired intervals. Its WTL - MIL interval
  # excludes 0 (stop 50); its stages sum to 1 h 33 min on an AVX-512 machine's 2 cores, ~2 h
  # 30 min projected on the AVX2 ones (docs/vision.md); seeds 0 and 1 are the preset's
  vision_cpu_seeds4:
    gripper_demos: *camera_demos
    gripper_keypoint_encoder: *vision_cpu_encoder
    gripper_bc: {<<: *keypoint_train, seeds: &four_seeds [0, 1, 2, 3]}
    gripper_mil: {<<: *keypoint_mil, seeds: *four_seeds}
    gripper_wtl_trial: {<<: *keypoint_wtl_trial, seeds: *four_seeds}
    gripper_trials: *keypoint_trials
    gripper_wtl: {<<: *keypoint_wtl, seeds: *four_seeds}
    gripper_rollouts: *keypoint_rollouts
  # the paper's vision scale (appendix C.2: 60k steps, batch 8 tasks, 5 seeds); for a GPU
  vision_paper:
    gripper_demos: {<<: *camera_demos, extra_train_tasks: 0}
    gripper_bc: &vision_paper_train
      steps: 60000
      batch_tasks: 8
      target_steps: 40
      lr: 0.0005
      seeds: [0, 1, 2, 3, 4]
      snapshots: 10
      log_every: 1000
      policy_config: &vision_paper_policy
        <<: *gripper_policy
        image_key: observation.images.scene
        state_dims: [0, 1, 2, 3, 4, 5, 6]
        mdn_components: 20
    gripper_mil: {<<: *vision_paper_train, ema_decay: 0, deps: {demos: gripper_demos}, policy_config: {<<: *vision_paper_policy, demo_embedding: temporal_conv}}
    gripper_wtl_trial: {<<: *vision_paper_train, deps: {demos: gripper_demos}, policy_config: {<<: *vision_paper_policy, demo_embedding: temporal_conv}}
    gripper_trials: {trials_per_task: 1, batch_envs: 32, deps: {demos: gripper_demos}}
    gripper_wtl:
      <<: *vision_paper_train
      ema_decay: 0
      deps: {demos: gripper_demos}
      policy_config:
        <<: *vision_paper_policy
        demo_embedding: temporal_conv
        trial_embedding: temporal_conv
        use_trial_success: true
    gripper_rollouts: {repeats: 1, batch_envs: 40, deps: {mil_maml: null}}
  # The default pipeline with other seeds for every stream: other tasks and demonstrations,
  # other training seeds, other trials, other meta-test layouts and bootstrap resamples.
  # The ranking holds under it on both suites (docs/reacher.md, docs/gripper_results.md).
  reseed:
    reacher_demos: {seed: 1}
    reacher_bc: &reseed_reacher {seeds: [2, 3]}
    reacher_mil: *reseed_reacher
    reacher_mil_maml: *reseed_reacher
    reacher_wtl_trial: *reseed_reacher
    reacher_trials: {seed: 1}
    reacher_wtl: *reseed_reacher
    reacher_rollouts: {seed: 1}
    reacher_eval: {seed: 1}
    gripper_demos: {seed: 1}
    gripper_demos_dart: {seed: 1}
    gripper_demos_4_per_task: {seed: 1}
    gripper_bc: &reseed_gripper {seeds: [5, 6, 7, 8, 9]}
    gripper_mil: *reseed_gripper
    gripper_mil_maml: *reseed_gripper
    gripper_wtl_trial: *reseed_gripper
    gripper_trials: {seed: 1}
    gripper_wtl: *reseed_gripper
    gripper_rollouts: {seed: 1}
    gripper_eval: {seed: 1}
    gripper_sac_finetune: {seed: 1, bc_seeds: [5]}
    gripper_bc_sac: {seed: 1}
  paper:     # the paper's scale (appendix B, C.1): 10,000 / 1,000 tasks, 50k steps, batch 100
    reacher_demos: {n_train_tasks: 10000, n_val_tasks: 100, n_test_tasks: 1000, batch_envs: 128}
    reacher_bc: {steps: 50000, seeds: [0, 1, 2, 3, 4], snapshots: 10, log_every: 500}
    reacher_mil: {steps: 50000, seeds: [0, 1, 2, 3, 4], snapshots: 10, log_every: 500}
    reacher_mil_maml: {steps: 50000, seeds: [0, 1, 2, 3, 4], snapshots: 10, log_every: 500}
    reacher_wtl_trial: {steps: 50000, seeds: [0, 1, 2, 3, 4], snapshots: 10, log_every: 500}
    reacher_wtl: {steps: 50000, seeds: [0, 1, 2, 3, 4], snapshots: 10, log_every: 500}
    reacher_rollouts: {curve_tasks: 50}
    # the gripper's (appendix C.2): 500k steps, batch 8 tasks, 5 seeds, full target demos
    gripper_demos: {extra_train_tasks: 0}
    gripper_bc: &gripper_paper
      {steps: 500000, batch_tasks: 8, target_steps: 40, seeds: [0, 1, 2, 3, 4], snapshots: 10, log_every: 5000}
    gripper_mil: {<<: *gripper_paper, ema_decay: 0, deps: {demos: gripper_demos}}   # the paper's demos: no DART
    gripper_mil_maml: {<<: *gripper_paper, deps: {demos: gripper_demos}}
    # the paper's 1,536 demos (2 per task) for pi_I, the trials and pi_II too
    gripper_wtl_trial: {<<: *gripper_paper, deps: {demos: gripper_demos}}
    gripper_trials: {trials_per_task: 1, deps: {demos: gripper_demos}}
    gripper_wtl: {<<: *gripper_paper, ema_decay: 0, deps: {demos: gripper_demos}}
    gripper_rollouts: {repeats: 1}   # the paper's one run of Algorithm 2 per task
    # all 40 meta-test tasks, 4 agents per task (appendix C.4), up to 3,000 trials each
    gripper_sac_finetune:
      n_tasks: 40
      agents_per_task: 4
      budgets: [0, 1, 10, 100, 300, 1000, 1500, 2000, 2500, 3000]
