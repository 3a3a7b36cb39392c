"""The timeline FML editor: one QGraphicsScene of light items over core.authoring's layout."""
