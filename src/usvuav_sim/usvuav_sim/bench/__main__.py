"""``python -m usvuav_sim.bench``: :func:`usvuav_sim.bench.cli.main`."""

from usvuav_sim.bench.cli import main

if __name__ == "__main__":
    main()
