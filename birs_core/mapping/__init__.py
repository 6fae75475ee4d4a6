"""Metric maps from the building model: occupancy grid, costmap, ROS map_server files."""
