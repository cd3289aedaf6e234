"""pushrec: learning capture points for humanoid push recovery."""

from pushrec.kernel_cache import use_kernel_cache

__version__ = "0.1.0"

use_kernel_cache()  # before any compiled kernel is defined (see pushrec.kernel_cache)
