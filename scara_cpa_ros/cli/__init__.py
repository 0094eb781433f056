"""The scara-cpa command line."""
