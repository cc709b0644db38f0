"""Pure geometry on numpy arrays: rigid transforms, convex parts and primitive builders."""
