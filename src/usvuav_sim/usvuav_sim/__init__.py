"""usvuav_sim: plant models, environment, simulator node, recorder and run tools."""
