# Local ground heights of one sweep on a regular x-y grid, from the ground stage.
# header.stamp is the sweep's stamp, header.frame_id the cloud's frame (heights are z in it).
# Cell (ix, iy) spans x in [origin_x + ix * resolution, + resolution), y likewise; its height is
# the mean z of the sweep's ground points in it, NaN where it has none.
std_msgs/Header header
float32 origin_x
float32 origin_y
float32 resolution
uint32 width
uint32 height
float32[] heights   # row-major: index iy * width + ix
