"""rules: importing it installs ``uavintercept.jit``'s cache locator first, so that every
function compiled here is cached under the package's source stamp."""

import uavintercept.jit  # noqa: F401
