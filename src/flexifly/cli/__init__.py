"""The flexifly command."""
