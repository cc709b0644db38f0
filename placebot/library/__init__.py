"""The object and area library: meshes checked, decomposed and given grasps once, kept in a
folder, and then usable by name everywhere a database name is (``placebot library ...``)."""
