"""python -m usvuav_sim.campaign FILE: a campaign (usvuav_sim.campaign.cli)."""

from usvuav_sim.campaign.cli import main

if __name__ == "__main__":
    main()
