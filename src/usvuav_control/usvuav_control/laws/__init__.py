"""The control laws: the paper's adaptive fuzzy DSC laws of the ship and the drone, the classic
baselines, and their building blocks. Each law is registered by name in usvuav_control's setup.py."""
