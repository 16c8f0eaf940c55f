<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="en" sourcelanguage="en">
    <context>
        <name>Resect</name>
        <message>
            <location filename="../../plugin/camera_actions.py" line="62" />
            <source>Load a camera JSON</source>
            <translation>Load a camera JSON</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="63" />
            <source>Camera JSON (*.json)</source>
            <translation>Camera JSON (*.json)</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="87" />
            <source>Save the camera JSON</source>
            <translation>Save the camera JSON</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="42" />
            <source>Camera: remembered for this image</source>
            <translation>Camera: remembered for this image</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="53" />
            <source>No camera EXIF in this image: enter the camera or load a camera JSON</source>
            <translation>No camera EXIF in this image: enter the camera or load a camera JSON</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="81" />
            <source>Camera: {0}</source>
            <translation>Camera: {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="49" />
            <source>Camera: from the image's EXIF ({0})</source>
            <translation>Camera: from the image's EXIF ({0})</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="78" />
            <source>The camera is for {0} × {1} px, the image is {2} × {3} px: the image's size is used</source>
            <translation>The camera is for {0} × {1} px, the image is {2} × {3} px: the image's size is used</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="96" />
            <source>Camera written to {0}</source>
            <translation>Camera written to {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/commands.py" line="16" />
            <source>Add pair {0}</source>
            <translation>Add pair {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/commands.py" line="34" />
            <source>Delete pair(s) {0}</source>
            <translation>Delete pair(s) {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/dem_heights.py" line="53" />
            <source>{0}: a DEM must be a raster file (GDAL), not a {1} layer</source>
            <translation>{0}: a DEM must be a raster file (GDAL), not a {1} layer</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="73" />
            <source>Resect — space resection</source>
            <translation>Resect — space resection</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="330" />
            <source>Open the image</source>
            <translation>Open the image</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="331" />
            <source>Images (*.tif *.tiff *.jpg *.jpeg *.png *.jp2 *.vrt);;All files (*)</source>
            <translation>Images (*.tif *.tiff *.jpg *.jpeg *.png *.jp2 *.vrt);;All files (*)</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="385" />
            <source>Solving the pairs of this image…</source>
            <translation>Solving the pairs of this image…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="453" />
            <source>No redundancy: residuals are zero by construction</source>
            <translation>No redundancy: residuals are zero by construction</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="632" />
            <source>Pick at least 3 pairs: a point on the image, then its control point on the map.</source>
            <translation>Pick at least 3 pairs: a point on the image, then its control point on the map.</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="251" />
            <source>Monoplot: click vertices on the image; right click or Enter finishes, Backspace takes the last one back, Esc drops the shape.</source>
            <translation>Monoplot: click vertices on the image; right click or Enter finishes, Backspace takes the last one back, Esc drops the shape.</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="430" />
            <source>Next: open the image (toolbar or Inputs tab), choose the control point layer, then pick pairs.</source>
            <translation>Next: open the image (toolbar or Inputs tab), choose the control point layer, then pick pairs.</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="433" />
            <source>Next: choose the control point layer in the Inputs tab, then pick pairs.</source>
            <translation>Next: choose the control point layer in the Inputs tab, then pick pairs.</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="389" />
            <source>No pairs on this image yet: pick them.</source>
            <translation>No pairs on this image yet: pick them.</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="437" />
            <source>{0} control point(s) paired, {1} needed to solve</source>
            <translation>{0} control point(s) paired, {1} needed to solve</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="486" />
            <source>No consistent pose with every point: {0}</source>
            <translation>No consistent pose with every point: {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="497" />
            <source>Leave out point(s) {0}</source>
            <translation>Leave out point(s) {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="370" />
            <source>Camera: from the project</source>
            <translation>Camera: from the project</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="473" />
            <source>The fit is poor. The robust solve finds a consistent pose without point(s) {0}.</source>
            <translation>The fit is poor. The robust solve finds a consistent pose without point(s) {0}.</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="388" />
            <source>{0} pair(s) picked on this image before.</source>
            <translation>{0} pair(s) picked on this image before.</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="442" />
            <source>Next: the camera ({0}); {1}.</source>
            <translation>Next: the camera ({0}); {1}.</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="547" />
            <source>The DEM {0} is not used: {1}</source>
            <translation>The DEM {0} is not used: {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="570" />
            <source>The DEM {0} cannot be used: {1}</source>
            <translation>The DEM {0} cannot be used: {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="361" />
            <source>Cannot open the image {0}: {1}</source>
            <translation>Cannot open the image {0}: {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="85" />
            <source>Open image…</source>
            <translation>Open image…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="86" />
            <source>Pick pairs (image, then map)</source>
            <translation>Pick pairs (image, then map)</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="88" />
            <source>Zoom to the whole image</source>
            <translation>Zoom to the whole image</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="89" />
            <source>Zoom the image to its previous view</source>
            <translation>Zoom the image to its previous view</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="91" />
            <source>Zoom the image to its next view</source>
            <translation>Zoom the image to its next view</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="95" />
            <source>Magnifier of the image under the cursor</source>
            <translation>Magnifier of the image under the cursor</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="100" />
            <source>Undo pair edit</source>
            <translation>Undo pair edit</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="101" />
            <source>Redo pair edit</source>
            <translation>Redo pair edit</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="112" />
            <source>Delete the selected pairs</source>
            <translation>Delete the selected pairs</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="114" />
            <source>Import a Georeferencer .points file…</source>
            <translation>Import a Georeferencer .points file…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="116" />
            <source>Export a Georeferencer .points file…</source>
            <translation>Export a Georeferencer .points file…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="118" />
            <source>Import a GCP CSV…</source>
            <translation>Import a GCP CSV…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="120" />
            <source>Export a GCP CSV…</source>
            <translation>Export a GCP CSV…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="121" />
            <source>Export an OpenDroneMap gcp_list.txt…</source>
            <translation>Export an OpenDroneMap gcp_list.txt…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="123" />
            <source>Clear all pairs</source>
            <translation>Clear all pairs</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="125" />
            <source>Orthorectify…</source>
            <translation>Orthorectify…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="126" />
            <source>Monoplot: draw on the image, features on the DEM</source>
            <translation>Monoplot: draw on the image, features on the DEM</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="130" />
            <source>Link the image point to the chosen control point</source>
            <translation>Link the image point to the chosen control point</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="147" />
            <source>The image pixel under the cursor (0 = the top-left corner of the first pixel)</source>
            <translation>The image pixel under the cursor (0 = the top-left corner of the first pixel)</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="158" />
            <source>A vector layer (the control layer too) drawn on the image through the solved pose: heights from its Z, else from the DEM chosen below, else the control's mean height</source>
            <translation>A vector layer (the control layer too) drawn on the image through the solved pose: heights from its Z, else from the DEM chosen below, else the control's mean height</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="170" />
            <source>A raster of ground heights (band 1, in the control's height system): the heights of points without Z drawn on the image, the footprint on the terrain, and Z of ground points clicked on the map; none: the control's mean height</source>
            <translation>A raster of ground heights (band 1, in the control's height system): the heights of points without Z drawn on the image, the footprint on the terrain, and Z of ground points clicked on the map; none: the control's mean height</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="177" />
            <source>Open the image and choose the control layer, then pick pairs.</source>
            <translation>Open the image and choose the control layer, then pick pairs.</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="191" />
            <source>Link the image point just clicked to this control point</source>
            <translation>Link the image point just clicked to this control point</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="193" />
            <source>Link</source>
            <translation>Link</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="220" />
            <source>Inputs</source>
            <translation>Inputs</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="221" />
            <source>Result</source>
            <translation>Result</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="222" />
            <source>Report</source>
            <translation>Report</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="152" />
            <source>Draw in the image</source>
            <translation>Draw in the image</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="164" />
            <source>Heights from the DEM</source>
            <translation>Heights from the DEM</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="188" />
            <source>Control point</source>
            <translation>Control point</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="109" />
            <source>Undo: {0}</source>
            <translation>Undo: {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="111" />
            <source>Redo: {0}</source>
            <translation>Redo: {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="53" />
            <source>Import a .points file</source>
            <translation>Import a .points file</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="53" />
            <source>Georeferencer GCPs (*.points);;All files (*)</source>
            <translation>Georeferencer GCPs (*.points);;All files (*)</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="88" />
            <source>Export a .points file</source>
            <translation>Export a .points file</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="89" />
            <source>Georeferencer GCPs (*.points)</source>
            <translation>Georeferencer GCPs (*.points)</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="102" />
            <source>Import a GCP CSV</source>
            <translation>Import a GCP CSV</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="102" />
            <source>CSV (*.csv *.txt);;All files (*)</source>
            <translation>CSV (*.csv *.txt);;All files (*)</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="121" />
            <source>Export a GCP CSV</source>
            <translation>Export a GCP CSV</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="121" />
            <source>CSV (*.csv)</source>
            <translation>CSV (*.csv)</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="136" />
            <source>Export a gcp_list.txt</source>
            <translation>Export a gcp_list.txt</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="137" />
            <source>OpenDroneMap GCPs (*.txt)</source>
            <translation>OpenDroneMap GCPs (*.txt)</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="79" />
            <source>{0} pairs imported from {1}</source>
            <translation>{0} pairs imported from {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="78" />
            <source>Import {0}</source>
            <translation>Import {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="97" />
            <source>{0} pairs written to {1}</source>
            <translation>{0} pairs written to {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="81" />
            <source>({0} without a matching control point: not used until you give them an id or a Z)</source>
            <translation>({0} without a matching control point: not used until you give them an id or a Z)</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="67" />
            <source>{0}: cannot transform its map coordinates into the control layer's CRS {1} ({2})</source>
            <translation>{0}: cannot transform its map coordinates into the control layer's CRS {1} ({2})</translation>
        </message>
        <message>
            <location filename="../../plugin/image_canvas.py" line="50" />
            <source>GDAL cannot read it</source>
            <translation>GDAL cannot read it</translation>
        </message>
        <message>
            <location filename="../../plugin/image_canvas.py" line="64" />
            <source>no such file</source>
            <translation>no such file</translation>
        </message>
        <message>
            <location filename="../../plugin/image_canvas.py" line="66" />
            <source>a folder, not an image</source>
            <translation>a folder, not an image</translation>
        </message>
        <message>
            <location filename="../../plugin/image_canvas.py" line="73" />
            <source>not an image GDAL can read (no raster bands)</source>
            <translation>not an image GDAL can read (no raster bands)</translation>
        </message>
        <message>
            <location filename="../../plugin/image_overlay.py" line="132" />
            <source>Heights of {0} from the DEM: {1}</source>
            <translation>Heights of {0} from the DEM: {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/image_overlay.py" line="139" />
            <source>Cannot draw {0} in the image: {1}</source>
            <translation>Cannot draw {0} in the image: {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="53" />
            <source>f (mm)</source>
            <translation>f (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="53" />
            <source>x0 (mm)</source>
            <translation>x0 (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="53" />
            <source>y0 (mm)</source>
            <translation>y0 (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="53" />
            <source>px (mm)</source>
            <translation>px (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="54" />
            <source>py (mm)</source>
            <translation>py (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="58" />
            <source>Focal length (principal distance) in mm</source>
            <translation>Focal length (principal distance) in mm</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="59" />
            <source>Principal point x in mm, from the image centre (x right)</source>
            <translation>Principal point x in mm, from the image centre (x right)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="60" />
            <source>Principal point y in mm, from the image centre (y up)</source>
            <translation>Principal point y in mm, from the image centre (y up)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="61" />
            <source>Pixel size along the image's x axis (columns), mm</source>
            <translation>Pixel size along the image's x axis (columns), mm</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="62" />
            <source>Pixel size along the image's y axis (rows), mm</source>
            <translation>Pixel size along the image's y axis (rows), mm</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="63" />
            <source>Radial distortion k1, k2, k3 (Brown)</source>
            <translation>Radial distortion k1, k2, k3 (Brown)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="64" />
            <source>Decentring distortion p1, p2 (Brown)</source>
            <translation>Decentring distortion p1, p2 (Brown)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="407" />
            <source>camera</source>
            <translation>camera</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="133" />
            <source>Image</source>
            <translation>Image</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="141" />
            <source>Open…</source>
            <translation>Open…</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="145" />
            <source>Raster layer</source>
            <translation>Raster layer</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="146" />
            <source>(no image)</source>
            <translation>(no image)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="148" />
            <source>File</source>
            <translation>File</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="152" />
            <source>Ground control</source>
            <translation>Ground control</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="159" />
            <source>Point layer</source>
            <translation>Point layer</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="163" />
            <source>Id field</source>
            <translation>Id field</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="168" />
            <source>Empty: the Z of the point geometry</source>
            <translation>Empty: the Z of the point geometry</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="169" />
            <source>Z field</source>
            <translation>Z field</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="173" />
            <source>CRS</source>
            <translation>CRS</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="177" />
            <source>Camera</source>
            <translation>Camera</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="211" />
            <source>Load JSON…</source>
            <translation>Load JSON…</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="213" />
            <source>Load the camera from a camera JSON file</source>
            <translation>Load the camera from a camera JSON file</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="214" />
            <source>Save JSON…</source>
            <translation>Save JSON…</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="216" />
            <source>Save the camera as a camera JSON file</source>
            <translation>Save the camera as a camera JSON file</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="223" />
            <source>Solution</source>
            <translation>Solution</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="230" />
            <source>Method</source>
            <translation>Method</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="233" />
            <source>φ-ω-κ (pok)</source>
            <translation>φ-ω-κ (pok)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="234" />
            <source>ω-φ-κ (opk)</source>
            <translation>ω-φ-κ (opk)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="235" />
            <source>Angles</source>
            <translation>Angles</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="240" />
            <source>Angle unit</source>
            <translation>Angle unit</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="246" />
            <source>Frame</source>
            <translation>Frame</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="247" />
            <source>Robust solve (RANSAC)</source>
            <translation>Robust solve (RANSAC)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="249" />
            <source>Always solve robustly: RANSAC leaves out the points that disagree. Off, the robust solve still runs when there is no consistent pose or the fit is poor, and its result is offered</source>
            <translation>Always solve robustly: RANSAC leaves out the points that disagree. Off, the robust solve still runs when there is no consistent pose or the fit is poor, and its result is offered</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="258" />
            <source>Data snooping after the adjustment: flag the point with the largest test statistic above the critical value, or remove it and solve again until none is left (at least 4 points kept)</source>
            <translation>Data snooping after the adjustment: flag the point with the largest test statistic above the critical value, or remove it and solve again until none is left (at least 4 points kept)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="261" />
            <source>Data snooping</source>
            <translation>Data snooping</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="265" />
            <source>automatic</source>
            <translation>automatic</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="266" />
            <source>How many times longer than they are the residual vectors are drawn</source>
            <translation>How many times longer than they are the residual vectors are drawn</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="267" />
            <source>Residual vectors ×</source>
            <translation>Residual vectors ×</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="204" />
            <source>Image size</source>
            <translation>Image size</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="227" />
            <source>pyramid + collinearity adjustment</source>
            <translation>pyramid + collinearity adjustment</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="227" />
            <source>pyramid method only</source>
            <translation>pyramid method only</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="228" />
            <source>collinearity adjustment only</source>
            <translation>collinearity adjustment only</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="238" />
            <source>degrees</source>
            <translation>degrees</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="238" />
            <source>radians</source>
            <translation>radians</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="238" />
            <source>gon</source>
            <translation>gon</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="243" />
            <source>cartesian (no CRS)</source>
            <translation>cartesian (no CRS)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="243" />
            <source>local ENU</source>
            <translation>local ENU</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="244" />
            <source>map grid</source>
            <translation>map grid</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="255" />
            <source>flag the suspect</source>
            <translation>flag the suspect</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="255" />
            <source>remove suspects one by one</source>
            <translation>remove suspects one by one</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="256" />
            <source>off</source>
            <translation>off</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="294" />
            <source>Camera: typed in</source>
            <translation>Camera: typed in</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="328" />
            <source>none (cartesian coordinates)</source>
            <translation>none (cartesian coordinates)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="403" />
            <source>{0}: enter the focal length</source>
            <translation>{0}: enter the focal length</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="406" />
            <source>{0}: enter the pixel size</source>
            <translation>{0}: enter the pixel size</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="400" />
            <source>{0}: not a number ({1})</source>
            <translation>{0}: not a number ({1})</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="415" />
            <source>{0}: {1}</source>
            <translation>{0}: {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/magnifier.py" line="34" />
            <source>Resect — magnifier</source>
            <translation>Resect — magnifier</translation>
        </message>
        <message>
            <location filename="../../plugin/magnifier.py" line="120" />
            <source>×{0}  col {1:.2f}, row {2:.2f}</source>
            <translation>×{0}  col {1:.2f}, row {2:.2f}</translation>
        </message>
        <message>
            <location filename="../../plugin/map_ground.py" line="82" />
            <source>A ground point from the map needs its height: choose a DEM under “Heights from the DEM” (or click a control point)</source>
            <translation>A ground point from the map needs its height: choose a DEM under “Heights from the DEM” (or click a control point)</translation>
        </message>
        <message>
            <location filename="../../plugin/map_ground.py" line="90" />
            <source>The DEM {0} has no height at X {1:.3f}, Y {2:.3f} (outside it, or no data there)</source>
            <translation>The DEM {0} has no height at X {1:.3f}, Y {2:.3f} (outside it, or no data there)</translation>
        </message>
        <message>
            <location filename="../../plugin/map_ground.py" line="87" />
            <source>No height from the DEM {0}: {1}</source>
            <translation>No height from the DEM {0}: {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/map_ground.py" line="77" />
            <source>The map point cannot be transformed to {0}: {1}</source>
            <translation>The map point cannot be transformed to {0}: {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="91" />
            <source>it is not a valid image point</source>
            <translation>it is not a valid image point</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="473" />
            <source>Monoplot points</source>
            <translation>Monoplot points</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="473" />
            <source>Monoplot lines</source>
            <translation>Monoplot lines</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="473" />
            <source>Monoplot polygons</source>
            <translation>Monoplot polygons</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="496" />
            <source>New layer</source>
            <translation>New layer</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="498" />
            <source>The layer the monoplotted features go into (of the drawn geometry type), or a new memory layer in the control's CRS</source>
            <translation>The layer the monoplotted features go into (of the drawn geometry type), or a new memory layer in the control's CRS</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="106" />
            <source>planimetric: no ellipsoid</source>
            <translation>planimetric: no ellipsoid</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="152" />
            <source>Monoplot: solve the pose first</source>
            <translation>Monoplot: solve the pose first</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="154" />
            <source>Monoplot: choose the DEM layer</source>
            <translation>Monoplot: choose the DEM layer</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="279" />
            <source>point</source>
            <translation>point</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="279" />
            <source>line</source>
            <translation>line</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="279" />
            <source>polygon</source>
            <translation>polygon</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="492" />
            <source>Monoplot into</source>
            <translation>Monoplot into</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="87" />
            <source>its ray passes above the horizon and never meets the DEM</source>
            <translation>its ray passes above the horizon and never meets the DEM</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="88" />
            <source>its ray leaves the DEM's extent before it meets the terrain</source>
            <translation>its ray leaves the DEM's extent before it meets the terrain</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="89" />
            <source>its ray runs into a no-data area of the DEM</source>
            <translation>its ray runs into a no-data area of the DEM</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="90" />
            <source>the camera is below the DEM's surface</source>
            <translation>the camera is below the DEM's surface</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="167" />
            <source>choose the DEM layer</source>
            <translation>choose the DEM layer</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="177" />
            <source>solve the pose first</source>
            <translation>solve the pose first</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="238" />
            <source>Monoplot: cannot create the new layer</source>
            <translation>Monoplot: cannot create the new layer</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="424" />
            <source>Monoplot: click the first vertex</source>
            <translation>Monoplot: click the first vertex</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="105" />
            <source>on the ellipsoid {0}</source>
            <translation>on the ellipsoid {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="108" />
            <source>area {0}, perimeter {1} ({2})</source>
            <translation>area {0}, perimeter {1} ({2})</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="111" />
            <source>length {0} ({1})</source>
            <translation>length {0} ({1})</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="268" />
            <source>Monoplot: add a {0}</source>
            <translation>Monoplot: add a {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="410" />
            <source>Monoplot: {0} added to {1}{2}</source>
            <translation>Monoplot: {0} added to {1}{2}</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="427" />
            <source>Monoplot {0}: {1} vertices</source>
            <translation>Monoplot {0}: {1} vertices</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="428" />
            <source>last vertex Z {0:.2f} m, σ E/N/Z {1:.2f}/{2:.2f}/{3:.2f} m</source>
            <translation>last vertex Z {0:.2f} m, σ E/N/Z {1:.2f}/{2:.2f}/{3:.2f} m</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="253" />
            <source>Monoplot: the shape does not fit the geometry type of {0}</source>
            <translation>Monoplot: the shape does not fit the geometry type of {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="266" />
            <source>Monoplot: the layer {0} cannot be edited</source>
            <translation>Monoplot: the layer {0} cannot be edited</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="271" />
            <source>Monoplot: the layer {0} refused the feature</source>
            <translation>Monoplot: the layer {0} refused the feature</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="350" />
            <source>Monoplot: vertex {0} at pixel ({1:.1f}, {2:.1f}) refused: {3}</source>
            <translation>Monoplot: vertex {0} at pixel ({1:.1f}, {2:.1f}) refused: {3}</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="377" />
            <source>Monoplot: the {0} was dropped</source>
            <translation>Monoplot: the {0} was dropped</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="386" />
            <source>Monoplot: a {0} needs at least {1} vertices ({2} so far)</source>
            <translation>Monoplot: a {0} needs at least {1} vertices ({2} so far)</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="397" />
            <source>Monoplot: vertex {0} no longer meets the DEM: {1}</source>
            <translation>Monoplot: vertex {0} no longer meets the DEM: {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="248" />
            <source>Monoplot: cannot transform the shape into the CRS of {0} ({1})</source>
            <translation>Monoplot: cannot transform the shape into the CRS of {0} ({1})</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="346" />
            <source>Monoplot: {0}</source>
            <translation>Monoplot: {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="31" />
            <source>Orthorectify the image</source>
            <translation>Orthorectify the image</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="38" />
            <source>DEM</source>
            <translation>DEM</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="45" />
            <source>Ground pixel</source>
            <translation>Ground pixel</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="49" />
            <source>GeoTIFF (*.tif *.tiff)</source>
            <translation>GeoTIFF (*.tif *.tiff)</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="51" />
            <source>Output</source>
            <translation>Output</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="95" />
            <source>Cancel</source>
            <translation>Cancel</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="69" />
            <source>Orthorectify: solve the pose first</source>
            <translation>Orthorectify: solve the pose first</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="90" />
            <source>Orthorectify: choose the output file</source>
            <translation>Orthorectify: choose the output file</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="95" />
            <source>Orthorectifying {0}…</source>
            <translation>Orthorectifying {0}…</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="126" />
            <source>Orthophoto written: {0} ({1} × {2} pixels of {3:.3g} m)</source>
            <translation>Orthophoto written: {0} ({1} × {2} pixels of {3:.3g} m)</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="93" />
            <source>{0}: choose the DEM layer</source>
            <translation>{0}: choose the DEM layer</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="120" />
            <source>{0}: written, but QGIS cannot open it</source>
            <translation>{0}: written, but QGIS cannot open it</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="123" />
            <source>{0}: written, but it cannot be added to the project</source>
            <translation>{0}: written, but it cannot be added to the project</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="112" />
            <source>{0}: orthorectification cancelled, nothing written</source>
            <translation>{0}: orthorectification cancelled, nothing written</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="128" />
            <source>Written to {0} (the pixels are untouched).</source>
            <translation>Written to {0} (the pixels are untouched).</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="48" />
            <source>Save the report JSON</source>
            <translation>Save the report JSON</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="49" />
            <source>JSON (*.json)</source>
            <translation>JSON (*.json)</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="125" />
            <source>Written again to {0}: the image already had this orientation (same values).</source>
            <translation>Written again to {0}: the image already had this orientation (same values).</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="126" />
            <source>Written again to {0}: the orientation already in the image was replaced.</source>
            <translation>Written again to {0}: the orientation already in the image was replaced.</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="162" />
            <source>nothing</source>
            <translation>nothing</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="43" />
            <source>Report copied to the clipboard</source>
            <translation>Report copied to the clipboard</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="56" />
            <source>Nothing solved yet</source>
            <translation>Nothing solved yet</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="67" />
            <source>Solve first: there is no orientation to write</source>
            <translation>Solve first: there is no orientation to write</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="59" />
            <source>Report written to {0}</source>
            <translation>Report written to {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="90" />
            <source>Metadata written: {0}</source>
            <translation>Metadata written: {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="88" />
            <source>written again, the same values as before: {0}</source>
            <translation>written again, the same values as before: {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="89" />
            <source>written again, replacing the orientation that was there: {0}</source>
            <translation>written again, replacing the orientation that was there: {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="165" />
            <source>skipped: {0}</source>
            <translation>skipped: {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="72" />
            <source>The metadata writer is not available: {0}</source>
            <translation>The metadata writer is not available: {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="81" />
            <source>Cannot write the metadata of {0}: {1}</source>
            <translation>Cannot write the metadata of {0}: {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="134" />
            <source>nothing written</source>
            <translation>nothing written</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="138" />
            <source>Skipped:</source>
            <translation>Skipped:</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="140" />
            <source>Original kept as {0}</source>
            <translation>Original kept as {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="143" />
            <source>Notes:</source>
            <translation>Notes:</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="31" />
            <source>yes</source>
            <translation>yes</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="31" />
            <source>no</source>
            <translation>no</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="31" />
            <source>check</source>
            <translation>check</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="242" />
            <source>Edit {0} of pair {1}</source>
            <translation>Edit {0} of pair {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="277" />
            <source>(affected)</source>
            <translation>(affected)</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="277" />
            <source>⚠ left out</source>
            <translation>⚠ left out</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="277" />
            <source>⚠ removed</source>
            <translation>⚠ removed</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="278" />
            <source>⚠ disagrees</source>
            <translation>⚠ disagrees</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="287" />
            <source>The suspected gross error: the largest test statistic above the critical value</source>
            <translation>The suspected gross error: the largest test statistic above the critical value</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="288" />
            <source>Above the critical value only because another point's error spreads over the residuals: not flagged</source>
            <translation>Above the critical value only because another point's error spreads over the residuals: not flagged</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="290" />
            <source>Left out of the adjustment by the robust solve (RANSAC)</source>
            <translation>Left out of the adjustment by the robust solve (RANSAC)</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="291" />
            <source>Removed by iterated data snooping</source>
            <translation>Removed by iterated data snooping</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="292" />
            <source>The robust solve finds a consistent pose without this point</source>
            <translation>The robust solve finds a consistent pose without this point</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="250" />
            <source>An id cannot be empty</source>
            <translation>An id cannot be empty</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="154" />
            <source>id</source>
            <translation>id</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="154" />
            <source>col</source>
            <translation>col</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="154" />
            <source>row</source>
            <translation>row</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="154" />
            <source>use</source>
            <translation>use</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="154" />
            <source>vx px</source>
            <translation>vx px</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="155" />
            <source>vy px</source>
            <translation>vy px</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="155" />
            <source>|v| px</source>
            <translation>|v| px</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="155" />
            <source>w / τ</source>
            <translation>w / τ</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="157" />
            <source>Control point id (edit to link another control point)</source>
            <translation>Control point id (edit to link another control point)</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="158" />
            <source>Image column in pixels (0 = left edge of the first pixel)</source>
            <translation>Image column in pixels (0 = left edge of the first pixel)</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="159" />
            <source>Image row in pixels (0 = top edge of the first pixel)</source>
            <translation>Image row in pixels (0 = top edge of the first pixel)</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="160" />
            <source>Ground X (easting) in the control layer's CRS</source>
            <translation>Ground X (easting) in the control layer's CRS</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="161" />
            <source>Ground Y (northing) in the control layer's CRS</source>
            <translation>Ground Y (northing) in the control layer's CRS</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="162" />
            <source>Ground height</source>
            <translation>Ground height</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="163" />
            <source>yes: control point; no: not used; check: check point (not adjusted)</source>
            <translation>yes: control point; no: not used; check: check point (not adjusted)</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="164" />
            <source>Residual observed − computed along the photo x axis (right), pixels</source>
            <translation>Residual observed − computed along the photo x axis (right), pixels</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="165" />
            <source>Residual observed − computed along the photo y axis (up), pixels</source>
            <translation>Residual observed − computed along the photo y axis (up), pixels</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="166" />
            <source>Length of the residual vector, pixels</source>
            <translation>Length of the residual vector, pixels</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="167" />
            <source>Data snooping: the point's test statistic (τ per point, or the larger |w| of its coordinates); ⚠ marks the one suspect, the others above the critical value are only affected by it</source>
            <translation>Data snooping: the point's test statistic (τ per point, or the larger |w| of its coordinates); ⚠ marks the one suspect, the others above the critical value are only affected by it</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="268" />
            <source>{0} must be a finite number</source>
            <translation>{0} must be a finite number</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="298" />
            <source>{0} = {1:.2f}, critical value {2:.2f}</source>
            <translation>{0} = {1:.2f}, critical value {2:.2f}</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="253" />
            <source>Point {0} is already paired</source>
            <translation>Point {0} is already paired</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="261" />
            <source>use must be yes, no or check, not {0!r}</source>
            <translation>use must be yes, no or check, not {0!r}</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="266" />
            <source>{0} must be a number, not {1!r}</source>
            <translation>{0} must be a number, not {1!r}</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="91" />
            <source>No control point near the click (the tool snaps to the control layer's points).</source>
            <translation>No control point near the click (the tool snaps to the control layer's points).</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="124" />
            <source>Click the point on the image first</source>
            <translation>Click the point on the image first</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="132" />
            <source>Click a point on the image, then its control point on the map.</source>
            <translation>Click a point on the image, then its control point on the map.</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="146" />
            <source>Choose the control point layer first</source>
            <translation>Choose the control point layer first</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="62" />
            <source>Image point at col {0:.2f}, row {1:.2f}: now click its control point on the map (or the ground point itself anywhere on the map: Z from the DEM), or choose its id and press Link. Right-click cancels.</source>
            <translation>Image point at col {0:.2f}, row {1:.2f}: now click its control point on the map (or the ground point itself anywhere on the map: Z from the DEM), or choose its id and press Link. Right-click cancels.</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="88" />
            <source>Control point {0}: now click it on the image.</source>
            <translation>Control point {0}: now click it on the image.</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="115" />
            <source>Pair {0} added from the map (Z {1:.3f} from the DEM). Click the next point on the image.</source>
            <translation>Pair {0} added from the map (Z {1:.3f} from the DEM). Click the next point on the image.</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="161" />
            <source>Pair {0} added. Click the next point on the image.</source>
            <translation>Pair {0} added. Click the next point on the image.</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="155" />
            <source>Control point {0} has no Z: choose the Z field, or type Z in the table</source>
            <translation>Control point {0} has no Z: choose the Z field, or type Z in the table</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="169" />
            <source>Move pair {0}</source>
            <translation>Move pair {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="71" />
            <source>Point {0} is already paired: drag its marker to move it</source>
            <translation>Point {0} is already paired: drag its marker to move it</translation>
        </message>
        <message>
            <location filename="../../plugin/picking_aids.py" line="49" />
            <source>col {0:.2f}, row {1:.2f}</source>
            <translation>col {0:.2f}, row {1:.2f}</translation>
        </message>
        <message>
            <location filename="../../plugin/picking_aids.py" line="50" />
            <source>col {0:.2f}, row {1:.2f} (outside the image)</source>
            <translation>col {0:.2f}, row {1:.2f} (outside the image)</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="65" />
            <source>Cannot add the fields of {0}</source>
            <translation>Cannot add the fields of {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="94" />
            <source>Resect camera</source>
            <translation>Resect camera</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="99" />
            <source>Resect footprint</source>
            <translation>Resect footprint</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="115" />
            <source>Cannot update the layer {0}: {1}</source>
            <translation>Cannot update the layer {0}: {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="116" />
            <source>not editable</source>
            <translation>not editable</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="103" />
            <source>Cannot add the layer {0}</source>
            <translation>Cannot add the layer {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="136" />
            <source>No footprint: {0}</source>
            <translation>No footprint: {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/base.py" line="29" />
            <source>&lt;h3&gt;Conventions&lt;/h3&gt;&lt;ul&gt;&lt;li&gt;&lt;b&gt;Pixel&lt;/b&gt; (col, row): origin at the &lt;i&gt;top-left corner&lt;/i&gt; of the top-left pixel (GDAL's convention; the first pixel's centre is 0.5, 0.5).&lt;/li&gt;&lt;li&gt;&lt;b&gt;Photo&lt;/b&gt; (x, y) in mm: &lt;i&gt;x right, y up&lt;/i&gt;, origin at the image centre (digital) or the fiducial centre (scanned film); x = (col − W/2)·px, y = (H/2 − row)·py. The principal point (x0, y0) is given in the same system.&lt;/li&gt;&lt;li&gt;The image vector of a point is (x − x0, y − y0, −f): the camera looks along its −z axis.&lt;/li&gt;&lt;li&gt;&lt;b&gt;R&lt;/b&gt; = [[a1, a2, a3], [b1, b2, b3], [c1, c2, c3]] &lt;i&gt;maps image vectors to ground directions&lt;/i&gt;: (X − Xs, Y − Ys, Z − Zs) = λ·R·(x − x0, y − y0, −f); camera coordinates of a ground point are Rᵀ·(P − C).&lt;/li&gt;&lt;li&gt;&lt;b&gt;pok&lt;/b&gt; (φ-ω-κ, the textbooks' and the pyramid paper's): R = Rφ·Rω·Rκ, φ about y (Rφ = [[cos φ, 0, −sin φ], [0, 1, 0], [sin φ, 0, cos φ]]), ω about x, κ about z; tan φ = −a3/c3, sin ω = −b3, tan κ = b1/b2.&lt;/li&gt;&lt;li&gt;&lt;b&gt;opk&lt;/b&gt; (ω-φ-κ, PATB / Pix4D / OpenDroneMap): R = Rx(ω)·Ry(φ)·Rz(κ), all counter-clockwise; ω = atan2(−R23, R33), φ = asin(R13), κ = atan2(−R12, R11).&lt;/li&gt;&lt;li&gt;Residuals v = observed − computed, photo mm. Ground X, Y, Z in the CRS's easting/longitude-first order.&lt;/li&gt;&lt;/ul&gt;</source>
            <translation>&lt;h3&gt;Conventions&lt;/h3&gt;&lt;ul&gt;&lt;li&gt;&lt;b&gt;Pixel&lt;/b&gt; (col, row): origin at the &lt;i&gt;top-left corner&lt;/i&gt; of the top-left pixel (GDAL's convention; the first pixel's centre is 0.5, 0.5).&lt;/li&gt;&lt;li&gt;&lt;b&gt;Photo&lt;/b&gt; (x, y) in mm: &lt;i&gt;x right, y up&lt;/i&gt;, origin at the image centre (digital) or the fiducial centre (scanned film); x = (col − W/2)·px, y = (H/2 − row)·py. The principal point (x0, y0) is given in the same system.&lt;/li&gt;&lt;li&gt;The image vector of a point is (x − x0, y − y0, −f): the camera looks along its −z axis.&lt;/li&gt;&lt;li&gt;&lt;b&gt;R&lt;/b&gt; = [[a1, a2, a3], [b1, b2, b3], [c1, c2, c3]] &lt;i&gt;maps image vectors to ground directions&lt;/i&gt;: (X − Xs, Y − Ys, Z − Zs) = λ·R·(x − x0, y − y0, −f); camera coordinates of a ground point are Rᵀ·(P − C).&lt;/li&gt;&lt;li&gt;&lt;b&gt;pok&lt;/b&gt; (φ-ω-κ, the textbooks' and the pyramid paper's): R = Rφ·Rω·Rκ, φ about y (Rφ = [[cos φ, 0, −sin φ], [0, 1, 0], [sin φ, 0, cos φ]]), ω about x, κ about z; tan φ = −a3/c3, sin ω = −b3, tan κ = b1/b2.&lt;/li&gt;&lt;li&gt;&lt;b&gt;opk&lt;/b&gt; (ω-φ-κ, PATB / Pix4D / OpenDroneMap): R = Rx(ω)·Ry(φ)·Rz(κ), all counter-clockwise; ω = atan2(−R23, R33), φ = asin(R13), κ = atan2(−R12, R11).&lt;/li&gt;&lt;li&gt;Residuals v = observed − computed, photo mm. Ground X, Y, Z in the CRS's easting/longitude-first order.&lt;/li&gt;&lt;/ul&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/base.py" line="130" />
            <source>Space resection</source>
            <translation>Space resection</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="31" />
            <source>Export exterior orientations</source>
            <translation>Export exterior orientations</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="38" />
            <source>Collects the exterior orientations of many Resect report JSON files (one per image, e.g. from a batch run of &lt;i&gt;Space resection from control points&lt;/i&gt;) into one file, as &lt;code&gt;resect export&lt;/code&gt; does. Formats: &lt;b&gt;geotxt&lt;/b&gt; (OpenDroneMap's image geolocation file: X Y Z in the reports' CRS, Pix4D yaw/pitch/roll, accuracies), &lt;b&gt;metashape&lt;/b&gt; (Agisoft Metashape reference CSV; angles opk = ω, φ, κ of R = Rx(ω)·Ry(φ)·Rz(κ) to the CRS grid, or ypr relative to East-North-Up), &lt;b&gt;geopose&lt;/b&gt; (OGC GeoPose Basic-YPR, WGS 84), &lt;b&gt;stac&lt;/b&gt; (STAC Items with the perspective-imagery extension; its rotation matrix is Rᵀ). All reports of a block must share one CRS; the image name is the report's &lt;code&gt;image&lt;/code&gt; key, else the report file's name without .json.&lt;br&gt;</source>
            <translation>Collects the exterior orientations of many Resect report JSON files (one per image, e.g. from a batch run of &lt;i&gt;Space resection from control points&lt;/i&gt;) into one file, as &lt;code&gt;resect export&lt;/code&gt; does. Formats: &lt;b&gt;geotxt&lt;/b&gt; (OpenDroneMap's image geolocation file: X Y Z in the reports' CRS, Pix4D yaw/pitch/roll, accuracies), &lt;b&gt;metashape&lt;/b&gt; (Agisoft Metashape reference CSV; angles opk = ω, φ, κ of R = Rx(ω)·Ry(φ)·Rz(κ) to the CRS grid, or ypr relative to East-North-Up), &lt;b&gt;geopose&lt;/b&gt; (OGC GeoPose Basic-YPR, WGS 84), &lt;b&gt;stac&lt;/b&gt; (STAC Items with the perspective-imagery extension; its rotation matrix is Rᵀ). All reports of a block must share one CRS; the image name is the report's &lt;code&gt;image&lt;/code&gt; key, else the report file's name without .json.&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="34" />
            <source>photogrammetry,exterior orientation,export,opendronemap,geo.txt,metashape,geopose,stac</source>
            <translation>photogrammetry,exterior orientation,export,opendronemap,geo.txt,metashape,geopose,stac</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="51" />
            <source>Reports (JSON)</source>
            <translation>Reports (JSON)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="52" />
            <source>Format</source>
            <translation>Format</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="54" />
            <source>Metashape angles (opk or ypr; default opk)</source>
            <translation>Metashape angles (opk or ypr; default opk)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="58" />
            <source>Output file</source>
            <translation>Output file</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="92" />
            <source>{} orientations exported as {} to {}</source>
            <translation>{} orientations exported as {} to {}</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="45" />
            <source>Image footprint on the ground</source>
            <translation>Image footprint on the ground</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="71" />
            <source>Border points per side</source>
            <translation>Border points per side</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="74" />
            <source>Without a DEM: cut rays at this distance (m; empty: 50 × the camera's height above the surface)</source>
            <translation>Without a DEM: cut rays at this distance (m; empty: 50 × the camera's height above the surface)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="48" />
            <source>photogrammetry,footprint,coverage,camera position,dem,exterior orientation</source>
            <translation>photogrammetry,footprint,coverage,camera position,dem,exterior orientation</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="51" />
            <source>The polygon where the rays of the image border meet the DEM — or, without a DEM, the level surface Z = HEIGHT of the report's CRS (default the control's mean height, from the report) — and the projection centre, as &lt;code&gt;resect footprint&lt;/code&gt; does, in the report's CRS.&lt;br&gt;SAMPLES border points per side, corners included, in the order top, right, bottom, left. With a DEM a border ray that misses it (above the horizon, past its edge) gives the point where its track leaves the DEM's extent: the footprint reaches the edge of what the DEM knows. Without a DEM a ray that does not come down to the surface within MAX_DISTANCE (default 50 times the camera's height above it) is cut there.&lt;br&gt;&lt;b&gt;Outputs&lt;/b&gt;: the footprint (PolygonZ: image, surface, vertices, cut_at_dem_edge, cut_at_distance) and the camera (PointZ: image, X, Y, Z).&lt;br&gt;</source>
            <translation>The polygon where the rays of the image border meet the DEM — or, without a DEM, the level surface Z = HEIGHT of the report's CRS (default the control's mean height, from the report) — and the projection centre, as &lt;code&gt;resect footprint&lt;/code&gt; does, in the report's CRS.&lt;br&gt;SAMPLES border points per side, corners included, in the order top, right, bottom, left. With a DEM a border ray that misses it (above the horizon, past its edge) gives the point where its track leaves the DEM's extent: the footprint reaches the edge of what the DEM knows. Without a DEM a ray that does not come down to the surface within MAX_DISTANCE (default 50 times the camera's height above it) is cut there.&lt;br&gt;&lt;b&gt;Outputs&lt;/b&gt;: the footprint (PolygonZ: image, surface, vertices, cut_at_dem_edge, cut_at_distance) and the camera (PointZ: image, X, Y, Z).&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="69" />
            <source>Without a DEM: the ground's height Z (empty: the control's mean height)</source>
            <translation>Without a DEM: the ground's height Z (empty: the control's mean height)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="80" />
            <source>Footprint</source>
            <translation>Footprint</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="83" />
            <source>Camera position</source>
            <translation>Camera position</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="148" />
            <source>footprint on {}: {} vertices, {} cut at the DEM's edge, {} cut at the distance</source>
            <translation>footprint on {}: {} vertices, {} cut at the DEM's edge, {} cut at the distance</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="70" />
            <source>Write exterior orientation to image metadata</source>
            <translation>Write exterior orientation to image metadata</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="76" />
            <source>Writes the exterior orientation of a Resect report JSON (from &lt;i&gt;Space resection from control points&lt;/i&gt; or &lt;code&gt;resect solve --format json&lt;/code&gt;) into the image's metadata without touching its pixels, as &lt;code&gt;resect write-metadata&lt;/code&gt; does: the GDAL &lt;code&gt;EXTERIOR_ORIENTATION&lt;/code&gt; domain (in a GeoTIFF, else the .aux.xml sidecar), XMP (the Resect namespace and, with a CRS, Pix4D's &lt;code&gt;Camera:&lt;/code&gt;) and, with a CRS, EXIF GPS. Nothing is changed when anything fails. &lt;b&gt;Parts&lt;/b&gt;: a subset of gdal, xmp, exif (none chosen: all). The position is the report's, in its CRS; R and the angles keep the report's convention and unit; yaw/pitch/roll are relative to East-North-Up.&lt;br&gt;</source>
            <translation>Writes the exterior orientation of a Resect report JSON (from &lt;i&gt;Space resection from control points&lt;/i&gt; or &lt;code&gt;resect solve --format json&lt;/code&gt;) into the image's metadata without touching its pixels, as &lt;code&gt;resect write-metadata&lt;/code&gt; does: the GDAL &lt;code&gt;EXTERIOR_ORIENTATION&lt;/code&gt; domain (in a GeoTIFF, else the .aux.xml sidecar), XMP (the Resect namespace and, with a CRS, Pix4D's &lt;code&gt;Camera:&lt;/code&gt;) and, with a CRS, EXIF GPS. Nothing is changed when anything fails. &lt;b&gt;Parts&lt;/b&gt;: a subset of gdal, xmp, exif (none chosen: all). The position is the report's, in its CRS; R and the angles keep the report's convention and unit; yaw/pitch/roll are relative to East-North-Up.&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="73" />
            <source>photogrammetry,exterior orientation,metadata,xmp,exif,gdal,pix4d</source>
            <translation>photogrammetry,exterior orientation,metadata,xmp,exif,gdal,pix4d</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="88" />
            <source>Report (JSON)</source>
            <translation>Report (JSON)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="90" />
            <source>Parts (none: all)</source>
            <translation>Parts (none: all)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="92" />
            <source>Keep the original as IMAGE.orig</source>
            <translation>Keep the original as IMAGE.orig</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="94" />
            <source>Image written</source>
            <translation>Image written</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="95" />
            <source>Summary (JSON)</source>
            <translation>Summary (JSON)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="50" />
            <source>{}: written to {} ({})</source>
            <translation>{}: written to {} ({})</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="53" />
            <source>{}: skipped ({})</source>
            <translation>{}: skipped ({})</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="57" />
            <source>original kept as {}</source>
            <translation>original kept as {}</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="47" />
            <source>Monoplot image points on a DEM</source>
            <translation>Monoplot image points on a DEM</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="75" />
            <source>Point id field</source>
            <translation>Point id field</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="75" />
            <source>Image col (px) or x (mm) field</source>
            <translation>Image col (px) or x (mm) field</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="76" />
            <source>Image row (px) or y (mm) field</source>
            <translation>Image row (px) or y (mm) field</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="50" />
            <source>photogrammetry,monoplotting,dem,ray,intersection,oblique,image to ground</source>
            <translation>photogrammetry,monoplotting,dem,ray,intersection,oblique,image to ground</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="53" />
            <source>Intersects the ray of each image point with a DEM through a solved pose — the first point where the ray meets the terrain — as &lt;code&gt;resect monoplot&lt;/code&gt; does, with its precision propagated from the pose's covariance and the DEM's stated accuracy.&lt;br&gt;&lt;b&gt;Image points&lt;/b&gt;: a table or point layer (a CSV file opens as one) with pixel col, row or photo x, y (mm) fields (found by name when left empty; IMAGE_UNIT px or mm when the names do not say), or, with IMAGE_UNIT &lt;i&gt;geometry&lt;/i&gt;, points digitised on the photo opened in QGIS without georeferencing: QGIS shows such a raster one unit a pixel with the rows going down, so a point at (x, y) is pixel (col, row) = (x, −y).&lt;br&gt;&lt;b&gt;Output&lt;/b&gt;: one PointZ feature per image point, in the report's CRS: id, the image coordinates (col, row or photo_x, photo_y), X, Y, Z, &lt;i&gt;status&lt;/i&gt;, sX, sY, sZ (1σ in metres along East, North, Up at the point; along the CRS's axes for a grid or Cartesian report) and the distance from the projection centre. Status: &lt;b&gt;ok&lt;/b&gt;; &lt;b&gt;above_horizon&lt;/b&gt; (the ray climbs away from the DEM); &lt;b&gt;off_dem&lt;/b&gt; (it leaves the DEM's extent first); &lt;b&gt;no_data&lt;/b&gt; (it goes into a no-data hole); &lt;b&gt;below_dem&lt;/b&gt; (the camera is below the surface); &lt;b&gt;invalid&lt;/b&gt;. Points without a hit have no geometry.&lt;br&gt;</source>
            <translation>Intersects the ray of each image point with a DEM through a solved pose — the first point where the ray meets the terrain — as &lt;code&gt;resect monoplot&lt;/code&gt; does, with its precision propagated from the pose's covariance and the DEM's stated accuracy.&lt;br&gt;&lt;b&gt;Image points&lt;/b&gt;: a table or point layer (a CSV file opens as one) with pixel col, row or photo x, y (mm) fields (found by name when left empty; IMAGE_UNIT px or mm when the names do not say), or, with IMAGE_UNIT &lt;i&gt;geometry&lt;/i&gt;, points digitised on the photo opened in QGIS without georeferencing: QGIS shows such a raster one unit a pixel with the rows going down, so a point at (x, y) is pixel (col, row) = (x, −y).&lt;br&gt;&lt;b&gt;Output&lt;/b&gt;: one PointZ feature per image point, in the report's CRS: id, the image coordinates (col, row or photo_x, photo_y), X, Y, Z, &lt;i&gt;status&lt;/i&gt;, sX, sY, sZ (1σ in metres along East, North, Up at the point; along the CRS's axes for a grid or Cartesian report) and the distance from the projection centre. Status: &lt;b&gt;ok&lt;/b&gt;; &lt;b&gt;above_horizon&lt;/b&gt; (the ray climbs away from the DEM); &lt;b&gt;off_dem&lt;/b&gt; (it leaves the DEM's extent first); &lt;b&gt;no_data&lt;/b&gt; (it goes into a no-data hole); &lt;b&gt;below_dem&lt;/b&gt; (the camera is below the surface); &lt;b&gt;invalid&lt;/b&gt;. Points without a hit have no geometry.&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="74" />
            <source>Image points (table or point layer)</source>
            <translation>Image points (table or point layer)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="81" />
            <source>Image coordinates (auto: from the field names; geometry: points on the unreferenced photo)</source>
            <translation>Image coordinates (auto: from the field names; geometry: points on the unreferenced photo)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="86" />
            <source>Ground points</source>
            <translation>Ground points</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="87" />
            <source>Points on the DEM</source>
            <translation>Points on the DEM</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="136" />
            <source>{} of {} points on the DEM{}</source>
            <translation>{} of {} points on the DEM{}</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="62" />
            <source>GeoTIFF compression</source>
            <translation>GeoTIFF compression</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="38" />
            <source>photogrammetry,orthophoto,orthorectification,dem,oblique,cog,geotiff</source>
            <translation>photogrammetry,orthophoto,orthorectification,dem,oblique,cog,geotiff</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="41" />
            <source>Resamples the raw image onto a map grid of the report's CRS through the DEM and the solved pose, as &lt;code&gt;resect ortho&lt;/code&gt; does: a Cloud-Optimised GeoTIFF (tiled, compressed, with overviews) holding the image's bands plus a last band, &lt;b&gt;1&lt;/b&gt; = ground seen in the image, &lt;b&gt;2&lt;/b&gt; = ground hidden behind terrain (occluded: never filled with the pixels of the hill in front of it), no data outside the image or the DEM. Each map pixel's source pixel is computed exactly (collinearity, distortion); Resect's own compiled kernel interpolates the image bilinearly at those points (GDAL reads the image and writes the COG).&lt;br&gt;&lt;b&gt;Image&lt;/b&gt;: the raw photo the report's pose belongs to (its size must be the camera's). &lt;b&gt;Resolution&lt;/b&gt;: the ground pixel in metres; empty: the image's median ground sampling distance, coarser where the map would exceed twice the image's pixel count.&lt;br&gt;</source>
            <translation>Resamples the raw image onto a map grid of the report's CRS through the DEM and the solved pose, as &lt;code&gt;resect ortho&lt;/code&gt; does: a Cloud-Optimised GeoTIFF (tiled, compressed, with overviews) holding the image's bands plus a last band, &lt;b&gt;1&lt;/b&gt; = ground seen in the image, &lt;b&gt;2&lt;/b&gt; = ground hidden behind terrain (occluded: never filled with the pixels of the hill in front of it), no data outside the image or the DEM. Each map pixel's source pixel is computed exactly (collinearity, distortion); Resect's own compiled kernel interpolates the image bilinearly at those points (GDAL reads the image and writes the COG).&lt;br&gt;&lt;b&gt;Image&lt;/b&gt;: the raw photo the report's pose belongs to (its size must be the camera's). &lt;b&gt;Resolution&lt;/b&gt;: the ground pixel in metres; empty: the image's median ground sampling distance, coarser where the map would exceed twice the image's pixel count.&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="56" />
            <source>Image (the raw photo)</source>
            <translation>Image (the raw photo)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="60" />
            <source>Ground pixel (m; empty: the image's ground sampling distance)</source>
            <translation>Ground pixel (m; empty: the image's ground sampling distance)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="67" />
            <source>Orthophoto</source>
            <translation>Orthophoto</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="68" />
            <source>Columns</source>
            <translation>Columns</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="68" />
            <source>Rows</source>
            <translation>Rows</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="69" />
            <source>Ground pixel (m)</source>
            <translation>Ground pixel (m)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="69" />
            <source>Map pixels seen</source>
            <translation>Map pixels seen</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="70" />
            <source>Map pixels hidden behind terrain</source>
            <translation>Map pixels hidden behind terrain</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="113" />
            <source>wrote {}: {} × {} pixels of {} m, {} seen, {} hidden behind terrain</source>
            <translation>wrote {}: {} × {} pixels of {} m, {} seen, {} hidden behind terrain</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="44" />
            <source>&lt;h3&gt;Coordinates and heights&lt;/h3&gt;&lt;ul&gt;&lt;li&gt;&lt;b&gt;Report&lt;/b&gt;: the JSON of &lt;i&gt;Space resection from control points&lt;/i&gt; or &lt;code&gt;resect solve --format json&lt;/code&gt;. Ground coordinates are in the &lt;i&gt;report's CRS&lt;/i&gt; (easting/longitude first); outputs are written in it.&lt;/li&gt;&lt;li&gt;&lt;b&gt;Heights&lt;/b&gt; are in the report's height system: ellipsoidal for a 2-D or 3-D CRS (as the solve took them), gravity-related for a compound CRS (e.g. EPSG:32632+5773).&lt;/li&gt;&lt;li&gt;&lt;b&gt;DEM&lt;/b&gt;: any raster GDAL reads, in any CRS, one band of heights at the pixel centres, bilinear between them. Its heights are converted to the report's height system through PROJ when its CRS says which they are (a compound or 3-D CRS; a missing geoid grid is an error); a 2-D CRS says nothing, and its heights are then taken to be in the report's system (the log says so). &lt;i&gt;DEM CRS&lt;/i&gt; overrides the file's own.&lt;/li&gt;&lt;li&gt;&lt;b&gt;Pixels&lt;/b&gt; (col, row) are in the raw image, lens distortion included.&lt;/li&gt;&lt;/ul&gt;</source>
            <translation>&lt;h3&gt;Coordinates and heights&lt;/h3&gt;&lt;ul&gt;&lt;li&gt;&lt;b&gt;Report&lt;/b&gt;: the JSON of &lt;i&gt;Space resection from control points&lt;/i&gt; or &lt;code&gt;resect solve --format json&lt;/code&gt;. Ground coordinates are in the &lt;i&gt;report's CRS&lt;/i&gt; (easting/longitude first); outputs are written in it.&lt;/li&gt;&lt;li&gt;&lt;b&gt;Heights&lt;/b&gt; are in the report's height system: ellipsoidal for a 2-D or 3-D CRS (as the solve took them), gravity-related for a compound CRS (e.g. EPSG:32632+5773).&lt;/li&gt;&lt;li&gt;&lt;b&gt;DEM&lt;/b&gt;: any raster GDAL reads, in any CRS, one band of heights at the pixel centres, bilinear between them. Its heights are converted to the report's height system through PROJ when its CRS says which they are (a compound or 3-D CRS; a missing geoid grid is an error); a 2-D CRS says nothing, and its heights are then taken to be in the report's system (the log says so). &lt;i&gt;DEM CRS&lt;/i&gt; overrides the file's own.&lt;/li&gt;&lt;li&gt;&lt;b&gt;Pixels&lt;/b&gt; (col, row) are in the raw image, lens distortion included.&lt;/li&gt;&lt;/ul&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="86" />
            <source>Image and ground</source>
            <translation>Image and ground</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="107" />
            <source>DEM (heights; empty: the level surface below)</source>
            <translation>DEM (heights; empty: the level surface below)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="107" />
            <source>DEM (heights)</source>
            <translation>DEM (heights)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="94" />
            <source>Report (JSON from Space resection or resect solve)</source>
            <translation>Report (JSON from Space resection or resect solve)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="109" />
            <source>DEM band</source>
            <translation>DEM band</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="112" />
            <source>DEM CRS (overrides the file's; a compound CRS states its heights' datum)</source>
            <translation>DEM CRS (overrides the file's; a compound CRS states its heights' datum)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="116" />
            <source>DEM vertical accuracy (1σ, m; empty: not stated)</source>
            <translation>DEM vertical accuracy (1σ, m; empty: not stated)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="165" />
            <source>DEM {}: {} × {} posts</source>
            <translation>DEM {}: {} × {} posts</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="36" />
            <source>Project ground points into the image</source>
            <translation>Project ground points into the image</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="61" />
            <source>Ground X field (empty: point geometry)</source>
            <translation>Ground X field (empty: point geometry)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="62" />
            <source>Ground Y field (empty: point geometry)</source>
            <translation>Ground Y field (empty: point geometry)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="63" />
            <source>Ground Z field (empty: geometry Z or a Z field)</source>
            <translation>Ground Z field (empty: geometry Z or a Z field)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="39" />
            <source>photogrammetry,projection,collinearity,image,pixel,exterior orientation</source>
            <translation>photogrammetry,projection,collinearity,image,pixel,exterior orientation</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="42" />
            <source>Projects ground points into the raw image through a solved pose (the collinearity equations, lens distortion applied), as &lt;code&gt;resect project&lt;/code&gt; does.&lt;br&gt;&lt;b&gt;Ground points&lt;/b&gt;: a point layer or a table (a CSV file opens as one). Fields left empty are found by name: id; X, Y (also E/N, easting/northing); Z (also h, height, elevation). On a point layer X, Y come from the geometry — reprojected to the report's CRS when the layer is in another (Z is kept as it is: give it in the report's height system) — and Z from the geometry's Z, else a Z field. A table's X, Y, Z are in the report's CRS.&lt;br&gt;&lt;b&gt;Output&lt;/b&gt;: one PointZ feature per ground point, in the report's CRS: id, X, Y, Z, the pixel col, row, &lt;i&gt;status&lt;/i&gt; and depth (the distance along the optical axis). Status: &lt;b&gt;ok&lt;/b&gt; (in the image), &lt;b&gt;behind_camera&lt;/b&gt; (col, row empty), &lt;b&gt;outside_image&lt;/b&gt; (in front of the camera, outside the frame, or where the distortion cannot be inverted).&lt;br&gt;</source>
            <translation>Projects ground points into the raw image through a solved pose (the collinearity equations, lens distortion applied), as &lt;code&gt;resect project&lt;/code&gt; does.&lt;br&gt;&lt;b&gt;Ground points&lt;/b&gt;: a point layer or a table (a CSV file opens as one). Fields left empty are found by name: id; X, Y (also E/N, easting/northing); Z (also h, height, elevation). On a point layer X, Y come from the geometry — reprojected to the report's CRS when the layer is in another (Z is kept as it is: give it in the report's height system) — and Z from the geometry's Z, else a Z field. A table's X, Y, Z are in the report's CRS.&lt;br&gt;&lt;b&gt;Output&lt;/b&gt;: one PointZ feature per ground point, in the report's CRS: id, X, Y, Z, the pixel col, row, &lt;i&gt;status&lt;/i&gt; and depth (the distance along the optical axis). Status: &lt;b&gt;ok&lt;/b&gt; (in the image), &lt;b&gt;behind_camera&lt;/b&gt; (col, row empty), &lt;b&gt;outside_image&lt;/b&gt; (in front of the camera, outside the frame, or where the distortion cannot be inverted).&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="60" />
            <source>Ground points (point layer or table)</source>
            <translation>Ground points (point layer or table)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="68" />
            <source>Image points</source>
            <translation>Image points</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="69" />
            <source>Points in the image</source>
            <translation>Points in the image</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="86" />
            <source>X, Y reprojected from {} to the report's CRS {}; Z as given</source>
            <translation>X, Y reprojected from {} to the report's CRS {}; Z as given</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="120" />
            <source>{} of {} points in the image, {} behind the camera, {} outside it</source>
            <translation>{} of {} points in the image, {} behind the camera, {} outside it</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/provider.py" line="38" />
            <source>Resect — space resection {}</source>
            <translation>Resect — space resection {}</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="126" />
            <source>Space resection from control points</source>
            <translation>Space resection from control points</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="133" />
            <source>Computes the exterior orientation of one frame image — the projection centre (Xs, Ys, Zs) and the attitude — from ground control points measured in it: the pyramid method with redundant control points (Guan, Cheng &amp; Lü 2007) refined by the collinearity adjustment, as &lt;code&gt;resect solve&lt;/code&gt; does.&lt;br&gt;&lt;b&gt;Control points&lt;/b&gt;: a point layer or a table (a CSV opened as delimited text, a GeoPackage table or point layer) with one row per point, or a GCP CSV file (CONTROL_FILE, read as &lt;code&gt;resect solve&lt;/code&gt; reads it). Fields left empty are found by name: id; photo x, y (mm) or col, row (pixels); X, Y, Z; use (1/0, yes/no or check); σ columns sx, sy, sX, sY, sZ. On a point layer X, Y default to the geometry and Z to the geometry's Z (else a Z field).&lt;br&gt;&lt;b&gt;Camera&lt;/b&gt;: a camera JSON and/or the single values (which override the JSON).&lt;br&gt;&lt;b&gt;Frame&lt;/b&gt;: auto solves in a local East-North-Up frame when the control has a geographic, projected or compound CRS (the layer's, or CRS for a table) and takes the coordinates as Cartesian otherwise; local and grid need a CRS; cartesian takes the coordinates as they are (no CRS is passed).&lt;br&gt;&lt;b&gt;Gross errors&lt;/b&gt;: ROBUST runs RANSAC with P3P first (its outliers are named and left out); SNOOP flag names the point with the largest w-test above the critical value, iterate removes it and re-solves.&lt;br&gt;&lt;b&gt;Outputs&lt;/b&gt;: the report JSON (equal to &lt;code&gt;resect solve --format json&lt;/code&gt;); a point layer of the residuals, one PointZ feature per control point in its CRS (id, use, X, Y, Z, vx, vy, |v| = v in photo mm, v_px, Baarda's w-tests wx, wy); a PointZ layer with the projection centre, the six elements and their σ (std_…), σ0, and with a CRS the WGS 84 position and yaw/pitch/roll; optionally the orientation written into an image's metadata (as &lt;i&gt;Write exterior orientation to image metadata&lt;/i&gt;).&lt;br&gt;Angles: &lt;b&gt;pok&lt;/b&gt; = φ-ω-κ or &lt;b&gt;opk&lt;/b&gt; = ω-φ-κ, in deg, rad or gon.&lt;br&gt;</source>
            <translation>Computes the exterior orientation of one frame image — the projection centre (Xs, Ys, Zs) and the attitude — from ground control points measured in it: the pyramid method with redundant control points (Guan, Cheng &amp; Lü 2007) refined by the collinearity adjustment, as &lt;code&gt;resect solve&lt;/code&gt; does.&lt;br&gt;&lt;b&gt;Control points&lt;/b&gt;: a point layer or a table (a CSV opened as delimited text, a GeoPackage table or point layer) with one row per point, or a GCP CSV file (CONTROL_FILE, read as &lt;code&gt;resect solve&lt;/code&gt; reads it). Fields left empty are found by name: id; photo x, y (mm) or col, row (pixels); X, Y, Z; use (1/0, yes/no or check); σ columns sx, sy, sX, sY, sZ. On a point layer X, Y default to the geometry and Z to the geometry's Z (else a Z field).&lt;br&gt;&lt;b&gt;Camera&lt;/b&gt;: a camera JSON and/or the single values (which override the JSON).&lt;br&gt;&lt;b&gt;Frame&lt;/b&gt;: auto solves in a local East-North-Up frame when the control has a geographic, projected or compound CRS (the layer's, or CRS for a table) and takes the coordinates as Cartesian otherwise; local and grid need a CRS; cartesian takes the coordinates as they are (no CRS is passed).&lt;br&gt;&lt;b&gt;Gross errors&lt;/b&gt;: ROBUST runs RANSAC with P3P first (its outliers are named and left out); SNOOP flag names the point with the largest w-test above the critical value, iterate removes it and re-solves.&lt;br&gt;&lt;b&gt;Outputs&lt;/b&gt;: the report JSON (equal to &lt;code&gt;resect solve --format json&lt;/code&gt;); a point layer of the residuals, one PointZ feature per control point in its CRS (id, use, X, Y, Z, vx, vy, |v| = v in photo mm, v_px, Baarda's w-tests wx, wy); a PointZ layer with the projection centre, the six elements and their σ (std_…), σ0, and with a CRS the WGS 84 position and yaw/pitch/roll; optionally the orientation written into an image's metadata (as &lt;i&gt;Write exterior orientation to image metadata&lt;/i&gt;).&lt;br&gt;Angles: &lt;b&gt;pok&lt;/b&gt; = φ-ω-κ or &lt;b&gt;opk&lt;/b&gt; = ω-φ-κ, in deg, rad or gon.&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="167" />
            <source>Image x (mm) or col (px) field</source>
            <translation>Image x (mm) or col (px) field</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="168" />
            <source>Image y (mm) or row (px) field</source>
            <translation>Image y (mm) or row (px) field</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="172" />
            <source>Use field (1/0, yes/no, check)</source>
            <translation>Use field (1/0, yes/no, check)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="129" />
            <source>photogrammetry,resection,exterior orientation,camera pose,gcp,collinearity,pyramid</source>
            <translation>photogrammetry,resection,exterior orientation,camera pose,gcp,collinearity,pyramid</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="162" />
            <source>Control points (point layer or table)</source>
            <translation>Control points (point layer or table)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="165" />
            <source>…or a GCP CSV file (id, x, y | col, row, X, Y, Z[, use])</source>
            <translation>…or a GCP CSV file (id, x, y | col, row, X, Y, Z[, use])</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="177" />
            <source>Image coordinates (auto: from the field names x, y or col, row)</source>
            <translation>Image coordinates (auto: from the field names x, y or col, row)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="180" />
            <source>CRS of the ground coordinates (for a table, or a layer in an undefined CRS)</source>
            <translation>CRS of the ground coordinates (for a table, or a layer in an undefined CRS)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="183" />
            <source>Camera JSON</source>
            <translation>Camera JSON</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="184" />
            <source>Focal length f (mm)</source>
            <translation>Focal length f (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="185" />
            <source>Principal point x0 (mm, photo system)</source>
            <translation>Principal point x0 (mm, photo system)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="186" />
            <source>Principal point y0 (mm, photo system)</source>
            <translation>Principal point y0 (mm, photo system)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="187" />
            <source>Pixel size px (mm)</source>
            <translation>Pixel size px (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="188" />
            <source>Pixel size py (mm, empty: px)</source>
            <translation>Pixel size py (mm, empty: px)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="189" />
            <source>Image width W (pixels)</source>
            <translation>Image width W (pixels)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="190" />
            <source>Image height H (pixels)</source>
            <translation>Image height H (pixels)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="202" />
            <source>Angle convention (pok = φ-ω-κ, opk = ω-φ-κ)</source>
            <translation>Angle convention (pok = φ-ω-κ, opk = ω-φ-κ)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="208" />
            <source>Frame (auto: local with a geodetic CRS, else cartesian; cartesian: the coordinates as they are; local: topocentric ENU; grid: the map coordinates)</source>
            <translation>Frame (auto: local with a geodetic CRS, else cartesian; cartesian: the coordinates as they are; local: topocentric ENU; grid: the map coordinates)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="212" />
            <source>Robust estimation (RANSAC with P3P, outliers left out)</source>
            <translation>Robust estimation (RANSAC with P3P, outliers left out)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="214" />
            <source>Data snooping, Baarda's w-test (flag: name the suspect; iterate: remove it and re-solve; off)</source>
            <translation>Data snooping, Baarda's w-test (flag: name the suspect; iterate: remove it and re-solve; off)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="219" />
            <source>RANSAC threshold on |v| (image unit, or with one: 2px, 0.01mm)</source>
            <translation>RANSAC threshold on |v| (image unit, or with one: 2px, 0.01mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="221" />
            <source>RANSAC confidence (0..1)</source>
            <translation>RANSAC confidence (0..1)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="223" />
            <source>RANSAC: most triples drawn</source>
            <translation>RANSAC: most triples drawn</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="225" />
            <source>RANSAC random seed (reproducible draws)</source>
            <translation>RANSAC random seed (reproducible draws)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="227" />
            <source>A-priori image σ (mm) where the points give none</source>
            <translation>A-priori image σ (mm) where the points give none</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="229" />
            <source>Maximum iterations</source>
            <translation>Maximum iterations</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="236" />
            <source>Image to write the orientation into (optional)</source>
            <translation>Image to write the orientation into (optional)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="241" />
            <source>Residuals</source>
            <translation>Residuals</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="244" />
            <source>Projection centre</source>
            <translation>Projection centre</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="246" />
            <source>σ0 (mm)</source>
            <translation>σ0 (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="247" />
            <source>Control points used</source>
            <translation>Control points used</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="248" />
            <source>Converged</source>
            <translation>Converged</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="420" />
            <source>{} control points ({} used); solving ({}, frame {})</source>
            <translation>{} control points ({} used); solving ({}, frame {})</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="449" />
            <source>centre {}; σ0 = {} mm</source>
            <translation>centre {}; σ0 = {} mm</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="195" />
            <source>Distortion {} (Brown, photo mm)</source>
            <translation>Distortion {} (Brown, photo mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="408" />
            <source>Fields: {}</source>
            <translation>Fields: {}</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="431" />
            <source>warning [{}]: {}</source>
            <translation>warning [{}]: {}</translation>
        </message>
        <message>
            <location filename="../../plugin/resect_plugin.py" line="52" />
            <source>Resect: space resection</source>
            <translation>Resect: space resection</translation>
        </message>
        <message>
            <location filename="../../plugin/resect_plugin.py" line="54" />
            <source>Exterior orientation of an image from ground control points</source>
            <translation>Exterior orientation of an image from ground control points</translation>
        </message>
        <message>
            <location filename="../../plugin/resect_plugin.py" line="57" />
            <source>Resect</source>
            <translation>Resect</translation>
        </message>
        <message>
            <location filename="../../plugin/resect_plugin.py" line="59" />
            <source>Resect toolbar</source>
            <translation>Resect toolbar</translation>
        </message>
        <message>
            <location filename="../../plugin/resect_plugin.py" line="41" />
            <source>Could not register the Resect Processing provider</source>
            <translation>Could not register the Resect Processing provider</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="370" />
            <source>Keep it out</source>
            <translation>Keep it out</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="370" />
            <source>Keep them out</source>
            <translation>Keep them out</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="183" />
            <source>Warnings</source>
            <translation>Warnings</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="187" />
            <source>Metadata written</source>
            <translation>Metadata written</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="200" />
            <source>Save report JSON…</source>
            <translation>Save report JSON…</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="202" />
            <source>Write metadata</source>
            <translation>Write metadata</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="204" />
            <source>Write the orientation into the image's metadata (the pixels are never touched)</source>
            <translation>Write the orientation into the image's metadata (the pixels are never touched)</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="224" />
            <source>Copy report</source>
            <translation>Copy report</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="356" />
            <source>{0} and {1}</source>
            <translation>{0} and {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="365" />
            <source>Pose found with points {0} left out (they disagree by {1} px); keep them out?</source>
            <translation>Pose found with points {0} left out (they disagree by {1} px); keep them out?</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="387" />
            <source>Removed by data snooping: {0}.</source>
            <translation>Removed by data snooping: {0}.</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="388" />
            <source>Left out by the robust solve: {0}.</source>
            <translation>Left out by the robust solve: {0}.</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="389" />
            <source>The robust solve disagrees with: {0}.</source>
            <translation>The robust solve disagrees with: {0}.</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="390" />
            <source>Above the critical value only because of the suspect (not flagged): {0}.</source>
            <translation>Above the critical value only because of the suspect (not flagged): {0}.</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="152" />
            <source>value</source>
            <translation>value</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="152" />
            <source>σ</source>
            <translation>σ</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="152" />
            <source>unit</source>
            <translation>unit</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="315" />
            <source>No warnings.</source>
            <translation>No warnings.</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="325" />
            <source>Solved.</source>
            <translation>Solved.</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="327" />
            <source>Not converged.</source>
            <translation>Not converged.</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="362" />
            <source>Pose found with point {0} left out (it disagrees by {1} px); keep it out?</source>
            <translation>Pose found with point {0} left out (it disagrees by {1} px); keep it out?</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="306" />
            <source>σ0 = {0} mm{1} · {2} of {3} points used · {4}, {5} iterations · angles {6} · frame {7}</source>
            <translation>σ0 = {0} mm{1} · {2} of {3} points used · {4}, {5} iterations · angles {6} · frame {7}</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="385" />
            <source>Point {0} is the suspected gross error{1}: check its id, its image point and its ground coordinates.</source>
            <translation>Point {0} is the suspected gross error{1}: check its id, its image point and its ground coordinates.</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="314" />
            <source>Warnings ({0})</source>
            <translation>Warnings ({0})</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="319" />
            <source>point {0}: </source>
            <translation>point {0}: </translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="325" />
            <source>Solved in {0:.1f} ms.</source>
            <translation>Solved in {0:.1f} ms.</translation>
        </message>
        <message>
            <location filename="../../plugin/scale_bar.py" line="47" />
            <source>No residual vectors</source>
            <translation>No residual vectors</translation>
        </message>
        <message>
            <location filename="../../plugin/scale_bar.py" line="48" />
            <source>Residual vectors ×{0}: the bar is {1} px</source>
            <translation>Residual vectors ×{0}: the bar is {1} px</translation>
        </message>
        <message>
            <location filename="../../plugin/solver.py" line="258" />
            <source>Resect: solving</source>
            <translation>Resect: solving</translation>
        </message>
        <message>
            <location filename="../../plugin/solver.py" line="244" />
            <source>internal error in the solver: {0}</source>
            <translation>internal error in the solver: {0}</translation>
        </message>
    </context>
</TS>
