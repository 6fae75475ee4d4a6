"""BIRS, the Building Information Robotic System.

Stages, data flowing one way: ``bim`` (IFC → building model) → ``topology`` (hypergraph,
weights, planner) → ``mapping`` (occupancy grid, costmap) → ``navigation`` (A*, AMCL,
simulation, mission) → ``robot`` (the Zenoh node). ``protocol`` is shared by robot and GUI.
"""

__version__ = "0.1.0"
