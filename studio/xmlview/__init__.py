"""The FML source view, kept in step with the timeline both ways."""
