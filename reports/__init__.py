"""HTML rendering of verification results (jinja2 templates, autoescaped)."""
