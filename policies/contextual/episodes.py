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
    # the actions as a demonstrator commanded them in its own body, where that is not the
    # agent's (``actions`` are then the agent's imitation targets); None: they are ``actions``
    demonstrator_actions: np.ndarray | None = None

    @property
    def shown_actions(self) -> np.ndarray:
        """What watching the episode's actor shows of its actions."""
        return self.actions if self.demonstrator_actions is None else self.demonstrator_actions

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
            None if self.demonstrator_actions is None else self.demonstrator_actions[index],
        )
