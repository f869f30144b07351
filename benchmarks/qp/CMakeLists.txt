# Placeholder; filled in by the QP work.
