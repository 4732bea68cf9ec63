"""The guide's generated pages (``usvuav-docs``): written from the code and its outputs, never typed."""
