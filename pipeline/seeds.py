"""Every random stream of the pipeline, named, and the seeds drawn from it.

A reset seed is an exact encoding of (stream, keys): two different streams, or two different
key tuples of one stream, can never give the same seed, so an episode a policy is
conditioned on (a demonstration, a trial) never shares its layout with an episode it is
scored on. Gymnasium and numpy take seeds of any size (``np.random.SeedSequence``).

Streams and their keys (all non-negative ints):

| stream             | keys                                       | used by                        |
|--------------------|--------------------------------------------|--------------------------------|
| tasks              | stage seed                                 | sampling a suite's tasks       |
| demo               | stage seed, task id, demo k, attempt       | demonstrations (reset)         |
| demo_style         | stage seed, task id, demo k, attempt       | the expert's habits in a demo  |
| demonstrator       | stage seed, task id, demo k                | the demonstrator's own body    |
| training           | training seed                              | init and batches of a policy   |
| trial              | stage seed, policy seed, task id, trial l  | Phase I trials (reset)         |
| trial_actions      | stage seed, policy seed                    | pi_I's sampled actions         |
| trial_demos        | stage seed                                 | which demo conditions a trial  |
| meta_test_trial    | stage seed, task id                        | Algorithm 2's trial            |
| meta_test_final    | stage seed, task id                        | BC, MIL, expert, re-trial      |
| meta_test_style    | stage seed, task id                        | the expert's habits there      |
| meta_test_actions  | stage seed, policy seed                    | pi_I's sampled actions there   |
| curve_trial        | stage seed, task id                        | a snapshot's trial             |
| curve_final        | stage seed, task id                        | a snapshot's final episode     |
| curve_actions      | stage seed, policy seed, snapshot step     | pi_I's sampled actions there   |
| bc_sac_eval        | stage seed, task id, episode               | BC + SAC's held-out episodes   |
| bc_sac_agent       | stage seed, task id, bc seed, agent        | an SAC agent's own randomness  |
| bootstrap          | stage seed                                 | the scoring stages' resamples  |
| demo_noise         | stage seed, task id, demo k, attempt       | noise a demo executes (DART)   |
"""

from __future__ import annotations

import numpy as np

STREAMS = (
    "tasks",
    "demo",
    "demo_style",
    "demonstrator",
    "training",
    "trial",
    "trial_actions",
    "trial_demos",
    "meta_test_trial",
    "meta_test_final",
    "meta_test_style",
    "meta_test_actions",
    "curve_trial",
    "curve_final",
    "curve_actions",
    "bc_sac_eval",
    "bc_sac_agent",
    "bootstrap",
    "demo_noise",  # last: a new stream leaves every other stream's seeds as they were
)
# streams whose seeds reset episodes: no two of them may ever give the same seed
RESET_STREAMS = (
    "demo",
    "trial",
    "meta_test_trial",
    "meta_test_final",
    "curve_trial",
    "curve_final",
    "bc_sac_eval",
)
_KEY_BYTES = 8


def stream_seed(stream: str, *keys: int) -> int:
    """The seed of ``keys`` in ``stream``: a one-to-one encoding (marker byte, stream index,
    number of keys, each key in 8 bytes), so distinct (stream, keys) give distinct seeds."""
    if stream not in STREAMS:
        raise ValueError(f"unknown seed stream {stream!r}; streams: {', '.join(STREAMS)}")
    values = [int(k) for k in keys]
    if any(v < 0 or v >= 256**_KEY_BYTES for v in values):
        raise ValueError(f"seed stream {stream!r}: keys must be in [0, 2**64), got {values}")
    blob = bytes([1, STREAMS.index(stream), len(values)])
    blob += b"".join(v.to_bytes(_KEY_BYTES, "big") for v in values)
    return int.from_bytes(blob, "big")


def small_seed(stream: str, *keys: int) -> int:
    """A 31-bit seed drawn from ``stream_seed`` for libraries that take only small ints
    (torch.manual_seed, Stable-Baselines3). Not injective: never use it as a reset seed."""
    state = np.random.SeedSequence(stream_seed(stream, *keys)).generate_state(1)[0]
    return int(state) >> 1


def stream_rng(stream: str, *keys: int) -> np.random.Generator:
    return np.random.default_rng(stream_seed(stream, *keys))
