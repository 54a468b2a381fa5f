"""Files and signals: outputs written whole or not at all, SIGINT/SIGTERM at safe points, and
where the shipped data (models, scenarios) lives."""
