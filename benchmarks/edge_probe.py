"""Does a policy's demo embedding say where the demo put the object? A linear probe of the
pick-and-place demo embeddings for the demo's edge (near / far / left / right).

For every training seed of each policy stage given, the demo embedding (the first
``embedding_dim`` numbers of the policy's context, with the test-time subsampling) of every
pick-and-place demonstration; a multinomial logistic regression fitted on the meta-train
demos' embeddings and scored on the meta_val and meta-test demos'. The same probe on the
demo's last state (where the object ended) is the reference: the edge is in the data, so a
probe below it says the embedding lost it. Reads only the demos and the checkpoints.

Run:  uv run python benchmarks/edge_probe.py OUT/gripper_demos/<v> OUT/gripper_mil/<v> \\
          OUT/gripper_wtl/<v>
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

from env.gripper.scene import EDGES
from pipeline.checkpoints import seed_paths
from pipeline.episode_bank import EpisodeBank, load_episode_bank
from policies.contextual.context import demo_context, to_tensors, trial_context
from policies.contextual.modeling_contextual import TRIAL_SUCCESS
from policies.factory import load_policy

SPLITS = ("meta_train", "meta_val", "meta_test")


def pick_place_demos(bank: EpisodeBank) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per split: the pick-and-place demos' episode indices and their edges (EDGES index)."""
    out = {}
    for split in SPLITS:
        episodes, edges = [], []
        for task in bank.tasks_in(split):
            if task.facts["family"] == "pick_place":
                episodes += task.episodes
                edges += [EDGES.index(task.facts["edge"])] * len(task.episodes)
        out[split] = (np.array(episodes, dtype=np.int64), np.array(edges, dtype=np.int64))
    return out


@torch.no_grad()
def demo_embeddings(policy, bank: EpisodeBank, episodes: np.ndarray) -> np.ndarray:
    """(N, embedding_dim): the demo part of ``policy``'s context for these demos. A policy
    that also reads a trial is given the demo as its trial (the demo part does not see it)."""
    config = policy.config
    demos = bank.subset(episodes)
    batch = demo_context(config, demos)
    if config.uses_trial:
        batch.update(trial_context(config, demos))
        batch[TRIAL_SUCCESS] = np.ones(len(episodes), dtype=np.float32)
    context = policy.embed_context(to_tensors(batch, "cpu"))
    return context[:, : config.embedding_dim].numpy()


def last_states(bank: EpisodeBank, episodes: np.ndarray) -> np.ndarray:
    return bank.states[episodes, bank.lengths[episodes] - 1]


def probe_accuracy(
    train: tuple[np.ndarray, np.ndarray], tests: list[tuple[np.ndarray, np.ndarray]]
) -> list[float]:
    """Accuracy on each test set of an L2-regularised multinomial logistic regression fitted
    (full-batch L-BFGS, standardised features) on ``train``."""
    x, y = train
    mean, std = x.mean(0), x.std(0) + 1e-6
    features = torch.as_tensor((x - mean) / std, dtype=torch.float64)
    labels = torch.as_tensor(y)
    weights = torch.zeros(x.shape[1], len(EDGES), dtype=torch.float64, requires_grad=True)
    bias = torch.zeros(len(EDGES), dtype=torch.float64, requires_grad=True)
    optimizer = torch.optim.LBFGS([weights, bias], max_iter=500, line_search_fn="strong_wolfe")

    def closure():
        optimizer.zero_grad()
        logits = features @ weights + bias
        loss = torch.nn.functional.cross_entropy(logits, labels) + 1e-3 * weights.square().sum()
        loss.backward()
        return loss

    optimizer.step(closure)
    out = []
    with torch.no_grad():
        for xt, yt in tests:
            logits = torch.as_tensor((xt - mean) / std, dtype=torch.float64) @ weights + bias
            out.append(float((logits.argmax(1).numpy() == yt).mean()))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("demos", type=Path, help="a gripper_demos dataset version")
    parser.add_argument("policies", type=Path, nargs="+", help="policy stage versions")
    args = parser.parse_args()
    torch.set_num_threads(1)
    bank = load_episode_bank(args.demos)
    demos = pick_place_demos(bank)
    counts = ", ".join(f"{split} {len(demos[split][0])}" for split in SPLITS)
    print(f"pick-and-place demos: {counts}; accuracy (chance ~{1 / len(EDGES):.2f})")
    print("| features | seed | meta_train | meta_val | meta_test |")
    print("|---|---|---|---|---|")

    def report(name: str, seed: str, features: dict[str, np.ndarray]) -> None:
        sets = [(features[split], demos[split][1]) for split in SPLITS]
        accuracy = probe_accuracy(sets[0], sets)
        print(f"| {name} | {seed} | " + " | ".join(f"{a:.3f}" for a in accuracy) + " |")

    report("demo's last state", "-", {s: last_states(bank, demos[s][0]) for s in SPLITS})
    for root in args.policies:
        for seed, path in seed_paths(root).items():
            policy = load_policy(path)
            if policy.config.demo_embedding != "temporal_conv":
                raise SystemExit(
                    f"{path}: demo_embedding {policy.config.demo_embedding!r}; the probe reads "
                    "a temporal-conv demo embedding (MIL, pi_I, pi_II)"
                )
            features = {s: demo_embeddings(policy, bank, demos[s][0]) for s in SPLITS}
            report(f"{policy.name} ({root.parent.name})", str(seed), features)


if __name__ == "__main__":
    main()
