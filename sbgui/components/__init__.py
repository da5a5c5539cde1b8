"""Qt-free pieces of GUI state (observers, fit setup, curve bundles)."""
