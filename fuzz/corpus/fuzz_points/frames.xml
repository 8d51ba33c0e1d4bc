<?xml version="1.0"?>
<opencv_storage>
<frame_3 type_id="opencv-matrix">
  <rows>4</rows>
  <cols>2</cols>
  <dt>f</dt>
  <data>
    10.5 20.5 30.5 20.5 10.5 40.5 30.5 40.5</data></frame_3>
</opencv_storage>
