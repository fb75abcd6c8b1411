"""Requirement items of the shipped THSA example project; installed as package data (`verify init`)."""
