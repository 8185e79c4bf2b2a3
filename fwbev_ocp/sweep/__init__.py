"""YAML-parameterised sensitivity sweeps over the studies (issue: studies.sweep)."""
