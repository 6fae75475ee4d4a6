"""The headless robot-side process, served over Eclipse Zenoh."""
