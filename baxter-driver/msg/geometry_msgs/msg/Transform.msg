# The transform between two coordinate frames: translation (m) and rotation.
Vector3 translation
Quaternion rotation
