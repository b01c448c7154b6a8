"""Building blocks shared by every policy, chosen by configuration (one module each)."""
