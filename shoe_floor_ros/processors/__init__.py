"""Transport-free model processors, one per model: adapted live by ``ros.processor_node`` and
offline by ``offline.processor_stage``."""
