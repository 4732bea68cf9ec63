"""Live viewing: the run's topics on a Foxglove WebSocket server, and the shipped layout."""
