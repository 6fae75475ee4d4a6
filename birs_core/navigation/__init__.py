"""Low-level navigation: A*, AMCL, lidar, the Jackal model, the controller and the mission executor."""
