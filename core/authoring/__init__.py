"""The pure editing logic of the studio's timeline (no Qt): block layout from a resolved story
(layout.py), snapping (snapping.py), what a drag, resize, split, delete or palette drop does to
the document as core.fml edit commands (block_edits.py, palette.py, commands.py)."""
