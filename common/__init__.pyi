from common.checks import check_in_range
from common.files import replace_folder, write_atomic
from common.lazy import attach_stub

__all__ = ["attach_stub", "check_in_range", "replace_folder", "write_atomic"]
