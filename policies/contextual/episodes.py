"""Episodes as padded arrays: what a policy conditions on (demos, trials) and what samplers
index. The one type for every set of episodes, whether read from a dataset or just rolled out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class PaddedEpisodes:
    states: np.ndarray  # (E, T, S) float32, zero after each episode's length
    actions: np.ndarray  # (E, T, A)
    rewards: np.ndarray  # (E, T)
    lengths: np.ndarray  # (E,)
    success: np.ndarray  # (E,) any step succeeded
    images: np.ndarray | None = None  # (E, T, 3, 100, 100) uint8 camera views, if loaded

    def __len__(self) -> int:
        return len(self.lengths)

    def subset(self, index: np.ndarray) -> PaddedEpisodes:
        index = np.asarray(index)
        return PaddedEpisodes(
            self.states[index],
            self.actions[index],
            self.rewards[index],
            self.lengths[index],
            self.success[index],
            None if self.images is None else self.images[index],
        )
