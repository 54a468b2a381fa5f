"""What every layer shares and that depends on no layer: the errors, collision events, angle
conventions, lazy package exports and the provenance of outputs."""
