"""Built-in scenes: one module per physical problem, each defining ``SCENE``."""
