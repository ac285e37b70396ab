"""Stand-in for gym.error (nothing used)."""
