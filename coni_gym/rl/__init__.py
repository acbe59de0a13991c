"""Reinforcement learning with Stable-Baselines3 (the ``rl`` extra): features, adapter, training."""
