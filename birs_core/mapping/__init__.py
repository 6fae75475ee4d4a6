"""Metric maps from the building model: occupancy grid, costmap, ROS map_server files.

* :mod:`~birs_core.mapping.grid` - the :class:`OccupancyGrid` record and its array convention;
* :mod:`~birs_core.mapping.rasterize` - a storey → an occupancy grid (``rasterize_storey``);
* :mod:`~birs_core.mapping.costmap` - Nav2's inflation → a ``uint8`` :class:`Costmap` (``inflate``);
* :mod:`~birs_core.mapping.map_server` - ``map.yaml`` + ``.pgm`` out and back (the only file I/O);
* :mod:`~birs_core.mapping.preview` - PNG pictures for people and for the dashboard.

Import from the modules: this package imports none of them, so that reading the grid record
does not load numba, Pillow or PyYAML.
"""
