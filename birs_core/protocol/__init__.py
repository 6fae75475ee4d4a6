"""Key expressions and message schemas shared by the robot process and the dashboard."""
