<library path="lib/liblidar_tracking_nodelets">
</library>
