# sim_device: a synthetic device plugin (orientation, analog and button channels), so the
# device side of the plugin ABI runs end to end without hardware.
deixis_add_plugin(sim_device SOURCES sim_device.cpp)
