"""Stand-in for gym.utils.seeding (imported, not used)."""
