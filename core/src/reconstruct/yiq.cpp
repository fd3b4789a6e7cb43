// Placeholder while this module is being written; replaced in this change.
