"""usvuav_guidance: the asynchronous separate guidance of Section 3 (LVS, LVA) and reference profiles."""
