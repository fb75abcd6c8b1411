"""Requirement items: loading, integrity, review stamps, export."""
