"""The Voila supervisor dashboard."""
