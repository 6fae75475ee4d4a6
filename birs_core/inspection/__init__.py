"""As-built against as-planned: what the robot's lidar saw, compared with the building model (issue 23).

Above navigation (it reads scans and the map) and below robot: ``scans.py`` holds what a mission
sensed as plain arrays (a :class:`~birs_core.inspection.scans.ScanLog`, from a simulated mission
today, from the mission's bag later), ``compare.py`` finds the deviations room by room,
``report.py`` writes the JSON report and the pictures, ``bcf_export.py`` the BCF file.
"""
