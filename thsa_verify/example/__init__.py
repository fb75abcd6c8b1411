"""The shipped THSA example project (package data for `verify init` and runs outside a project)."""
