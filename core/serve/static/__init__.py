"""The page, its styles and scripts (package data, served by core.serve.server)."""
