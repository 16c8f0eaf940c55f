<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="zh_CN" sourcelanguage="en">
    <context>
        <name>Resect</name>
        <message>
            <location filename="../../plugin/camera_actions.py" line="62" />
            <source>Load a camera JSON</source>
            <translation>加载相机 JSON</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="63" />
            <source>Camera JSON (*.json)</source>
            <translation>相机 JSON (*.json)</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="87" />
            <source>Save the camera JSON</source>
            <translation>保存相机 JSON</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="42" />
            <source>Camera: remembered for this image</source>
            <translation>相机：沿用此影像上次的参数</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="53" />
            <source>No camera EXIF in this image: enter the camera or load a camera JSON</source>
            <translation>此影像没有相机 EXIF：请输入相机参数或加载相机 JSON</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="81" />
            <source>Camera: {0}</source>
            <translation>相机：{0}</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="49" />
            <source>Camera: from the image's EXIF ({0})</source>
            <translation>相机：来自影像的 EXIF（{0}）</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="78" />
            <source>The camera is for {0} × {1} px, the image is {2} × {3} px: the image's size is used</source>
            <translation>相机参数对应 {0} × {1} 像素，影像为 {2} × {3} 像素：采用影像的尺寸</translation>
        </message>
        <message>
            <location filename="../../plugin/camera_actions.py" line="96" />
            <source>Camera written to {0}</source>
            <translation>相机参数已写入 {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/commands.py" line="16" />
            <source>Add pair {0}</source>
            <translation>添加点对 {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/commands.py" line="34" />
            <source>Delete pair(s) {0}</source>
            <translation>删除点对 {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/dem_heights.py" line="53" />
            <source>{0}: a DEM must be a raster file (GDAL), not a {1} layer</source>
            <translation>{0}：DEM 必须是栅格文件（GDAL），而不是 {1} 图层</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="73" />
            <source>Resect — space resection</source>
            <translation>Resect — 空间后方交会</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="330" />
            <source>Open the image</source>
            <translation>打开影像</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="331" />
            <source>Images (*.tif *.tiff *.jpg *.jpeg *.png *.jp2 *.vrt);;All files (*)</source>
            <translation>影像 (*.tif *.tiff *.jpg *.jpeg *.png *.jp2 *.vrt);;所有文件 (*)</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="385" />
            <source>Solving the pairs of this image…</source>
            <translation>正在解算此影像的点对…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="453" />
            <source>No redundancy: residuals are zero by construction</source>
            <translation>无多余观测：残差按构造为零</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="632" />
            <source>Pick at least 3 pairs: a point on the image, then its control point on the map.</source>
            <translation>至少采集 3 个点对：先在影像上点击像点，再在地图上点击对应的控制点。</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="251" />
            <source>Monoplot: click vertices on the image; right click or Enter finishes, Backspace takes the last one back, Esc drops the shape.</source>
            <translation>单像测图：在影像上点击节点；右键或回车结束，退格键撤销最后一个节点，Esc 放弃图形。</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="430" />
            <source>Next: open the image (toolbar or Inputs tab), choose the control point layer, then pick pairs.</source>
            <translation>下一步：打开影像（工具栏或“输入”选项卡），选择控制点图层，然后采集点对。</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="433" />
            <source>Next: choose the control point layer in the Inputs tab, then pick pairs.</source>
            <translation>下一步：在“输入”选项卡中选择控制点图层，然后采集点对。</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="389" />
            <source>No pairs on this image yet: pick them.</source>
            <translation>此影像尚无点对：请采集。</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="437" />
            <source>{0} control point(s) paired, {1} needed to solve</source>
            <translation>已配对 {0} 个控制点，解算需要 {1} 个</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="486" />
            <source>No consistent pose with every point: {0}</source>
            <translation>使用全部点无法得到一致的位姿：{0}</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="497" />
            <source>Leave out point(s) {0}</source>
            <translation>剔除点 {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="370" />
            <source>Camera: from the project</source>
            <translation>相机：来自工程</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="473" />
            <source>The fit is poor. The robust solve finds a consistent pose without point(s) {0}.</source>
            <translation>拟合较差。稳健解算在去掉点 {0} 后得到一致的位姿。</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="388" />
            <source>{0} pair(s) picked on this image before.</source>
            <translation>此影像之前已采集 {0} 个点对。</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="442" />
            <source>Next: the camera ({0}); {1}.</source>
            <translation>下一步：相机（{0}）；{1}。</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="547" />
            <source>The DEM {0} is not used: {1}</source>
            <translation>未使用 DEM {0}：{1}</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="570" />
            <source>The DEM {0} cannot be used: {1}</source>
            <translation>无法使用 DEM {0}：{1}</translation>
        </message>
        <message>
            <location filename="../../plugin/dock.py" line="361" />
            <source>Cannot open the image {0}: {1}</source>
            <translation>无法打开影像 {0}：{1}</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="85" />
            <source>Open image…</source>
            <translation>打开影像…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="86" />
            <source>Pick pairs (image, then map)</source>
            <translation>采集点对（先影像，后地图）</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="88" />
            <source>Zoom to the whole image</source>
            <translation>缩放至整幅影像</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="89" />
            <source>Zoom the image to its previous view</source>
            <translation>影像缩放至上一视图</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="91" />
            <source>Zoom the image to its next view</source>
            <translation>影像缩放至下一视图</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="95" />
            <source>Magnifier of the image under the cursor</source>
            <translation>光标处影像的放大镜</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="100" />
            <source>Undo pair edit</source>
            <translation>撤销点对编辑</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="101" />
            <source>Redo pair edit</source>
            <translation>重做点对编辑</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="112" />
            <source>Delete the selected pairs</source>
            <translation>删除所选点对</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="114" />
            <source>Import a Georeferencer .points file…</source>
            <translation>导入地理配准器 .points 文件…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="116" />
            <source>Export a Georeferencer .points file…</source>
            <translation>导出地理配准器 .points 文件…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="118" />
            <source>Import a GCP CSV…</source>
            <translation>导入控制点 CSV…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="120" />
            <source>Export a GCP CSV…</source>
            <translation>导出控制点 CSV…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="121" />
            <source>Export an OpenDroneMap gcp_list.txt…</source>
            <translation>导出 OpenDroneMap gcp_list.txt…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="123" />
            <source>Clear all pairs</source>
            <translation>清除所有点对</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="125" />
            <source>Orthorectify…</source>
            <translation>正射纠正…</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="126" />
            <source>Monoplot: draw on the image, features on the DEM</source>
            <translation>单像测图：在影像上绘制，要素落在 DEM 上</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="130" />
            <source>Link the image point to the chosen control point</source>
            <translation>将影像点关联到所选控制点</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="147" />
            <source>The image pixel under the cursor (0 = the top-left corner of the first pixel)</source>
            <translation>光标下的影像像素（0 = 第一个像素的左上角）</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="158" />
            <source>A vector layer (the control layer too) drawn on the image through the solved pose: heights from its Z, else from the DEM chosen below, else the control's mean height</source>
            <translation>通过解算的姿态在影像上绘制的矢量图层（也可以是控制点图层）：高程取自其 Z，否则取自下方选择的 DEM，否则取控制点的平均高程</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="170" />
            <source>A raster of ground heights (band 1, in the control's height system): the heights of points without Z drawn on the image, the footprint on the terrain, and Z of ground points clicked on the map; none: the control's mean height</source>
            <translation>地面高程栅格（波段 1，与控制点同一高程系统）：用于影像上绘制的无 Z 点的高程、地形上的覆盖范围，以及在地图上点击的地面点的 Z；未选择时使用控制点的平均高程</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="177" />
            <source>Open the image and choose the control layer, then pick pairs.</source>
            <translation>打开影像并选择控制点图层，然后采集点对。</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="191" />
            <source>Link the image point just clicked to this control point</source>
            <translation>将刚点击的像点与此控制点关联</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="193" />
            <source>Link</source>
            <translation>关联</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="220" />
            <source>Inputs</source>
            <translation>输入</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="221" />
            <source>Result</source>
            <translation>结果</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="222" />
            <source>Report</source>
            <translation>报告</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="152" />
            <source>Draw in the image</source>
            <translation>在影像中绘制</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="164" />
            <source>Heights from the DEM</source>
            <translation>高程取自 DEM</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="188" />
            <source>Control point</source>
            <translation>控制点</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="109" />
            <source>Undo: {0}</source>
            <translation>撤销：{0}</translation>
        </message>
        <message>
            <location filename="../../plugin/dock_ui.py" line="111" />
            <source>Redo: {0}</source>
            <translation>重做：{0}</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="53" />
            <source>Import a .points file</source>
            <translation>导入 .points 文件</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="53" />
            <source>Georeferencer GCPs (*.points);;All files (*)</source>
            <translation>地理配准器控制点 (*.points);;所有文件 (*)</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="88" />
            <source>Export a .points file</source>
            <translation>导出 .points 文件</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="89" />
            <source>Georeferencer GCPs (*.points)</source>
            <translation>地理配准器控制点 (*.points)</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="102" />
            <source>Import a GCP CSV</source>
            <translation>导入控制点 CSV</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="102" />
            <source>CSV (*.csv *.txt);;All files (*)</source>
            <translation>CSV (*.csv *.txt);;所有文件 (*)</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="121" />
            <source>Export a GCP CSV</source>
            <translation>导出控制点 CSV</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="121" />
            <source>CSV (*.csv)</source>
            <translation>CSV (*.csv)</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="136" />
            <source>Export a gcp_list.txt</source>
            <translation>导出 gcp_list.txt</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="137" />
            <source>OpenDroneMap GCPs (*.txt)</source>
            <translation>OpenDroneMap 控制点 (*.txt)</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="79" />
            <source>{0} pairs imported from {1}</source>
            <translation>已从 {1} 导入 {0} 个点对</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="78" />
            <source>Import {0}</source>
            <translation>导入 {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="97" />
            <source>{0} pairs written to {1}</source>
            <translation>{0} 个点对已写入 {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="81" />
            <source>({0} without a matching control point: not used until you give them an id or a Z)</source>
            <translation>（{0} 个没有匹配的控制点：在给出编号或 Z 值之前不参与解算）</translation>
        </message>
        <message>
            <location filename="../../plugin/exchange_actions.py" line="67" />
            <source>{0}: cannot transform its map coordinates into the control layer's CRS {1} ({2})</source>
            <translation>{0}：无法将其地图坐标转换到控制点图层的坐标参考系 {1}（{2}）</translation>
        </message>
        <message>
            <location filename="../../plugin/image_canvas.py" line="50" />
            <source>GDAL cannot read it</source>
            <translation>GDAL 无法读取</translation>
        </message>
        <message>
            <location filename="../../plugin/image_canvas.py" line="64" />
            <source>no such file</source>
            <translation>文件不存在</translation>
        </message>
        <message>
            <location filename="../../plugin/image_canvas.py" line="66" />
            <source>a folder, not an image</source>
            <translation>这是一个文件夹，不是影像</translation>
        </message>
        <message>
            <location filename="../../plugin/image_canvas.py" line="73" />
            <source>not an image GDAL can read (no raster bands)</source>
            <translation>不是 GDAL 能读取的影像（没有栅格波段）</translation>
        </message>
        <message>
            <location filename="../../plugin/image_overlay.py" line="132" />
            <source>Heights of {0} from the DEM: {1}</source>
            <translation>从 DEM 取 {0} 的高程：{1}</translation>
        </message>
        <message>
            <location filename="../../plugin/image_overlay.py" line="139" />
            <source>Cannot draw {0} in the image: {1}</source>
            <translation>无法在影像中绘制 {0}：{1}</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="53" />
            <source>f (mm)</source>
            <translation>焦距 f (mm)</translation>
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
            <translation>像元 x (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="54" />
            <source>py (mm)</source>
            <translation>像元 y (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="58" />
            <source>Focal length (principal distance) in mm</source>
            <translation>焦距（主距），单位 mm</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="59" />
            <source>Principal point x in mm, from the image centre (x right)</source>
            <translation>像主点 x，单位 mm，自影像中心起算（x 向右）</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="60" />
            <source>Principal point y in mm, from the image centre (y up)</source>
            <translation>像主点 y，单位 mm，自影像中心起算（y 向上）</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="61" />
            <source>Pixel size along the image's x axis (columns), mm</source>
            <translation>沿影像 x 轴（列）的像元尺寸，mm</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="62" />
            <source>Pixel size along the image's y axis (rows), mm</source>
            <translation>沿影像 y 轴（行）的像元尺寸，mm</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="63" />
            <source>Radial distortion k1, k2, k3 (Brown)</source>
            <translation>径向畸变 k1, k2, k3（Brown 模型）</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="64" />
            <source>Decentring distortion p1, p2 (Brown)</source>
            <translation>偏心畸变 p1, p2（Brown 模型）</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="407" />
            <source>camera</source>
            <translation>相机</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="133" />
            <source>Image</source>
            <translation>影像</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="141" />
            <source>Open…</source>
            <translation>打开…</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="145" />
            <source>Raster layer</source>
            <translation>栅格图层</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="146" />
            <source>(no image)</source>
            <translation>（无影像）</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="148" />
            <source>File</source>
            <translation>文件</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="152" />
            <source>Ground control</source>
            <translation>地面控制</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="159" />
            <source>Point layer</source>
            <translation>点图层</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="163" />
            <source>Id field</source>
            <translation>编号字段</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="168" />
            <source>Empty: the Z of the point geometry</source>
            <translation>留空：使用点几何的 Z 值</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="169" />
            <source>Z field</source>
            <translation>Z 字段</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="173" />
            <source>CRS</source>
            <translation>坐标参考系</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="177" />
            <source>Camera</source>
            <translation>相机</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="211" />
            <source>Load JSON…</source>
            <translation>加载 JSON…</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="213" />
            <source>Load the camera from a camera JSON file</source>
            <translation>从相机 JSON 文件加载相机</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="214" />
            <source>Save JSON…</source>
            <translation>保存 JSON…</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="216" />
            <source>Save the camera as a camera JSON file</source>
            <translation>将相机保存为相机 JSON 文件</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="223" />
            <source>Solution</source>
            <translation>解算</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="230" />
            <source>Method</source>
            <translation>方法</translation>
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
            <translation>转角系统</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="240" />
            <source>Angle unit</source>
            <translation>角度单位</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="246" />
            <source>Frame</source>
            <translation>解算坐标系</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="247" />
            <source>Robust solve (RANSAC)</source>
            <translation>稳健解算（RANSAC）</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="249" />
            <source>Always solve robustly: RANSAC leaves out the points that disagree. Off, the robust solve still runs when there is no consistent pose or the fit is poor, and its result is offered</source>
            <translation>始终进行稳健解算：RANSAC 剔除不一致的点。关闭时，若无一致位姿或拟合较差，仍会运行稳健解算并提供其结果</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="258" />
            <source>Data snooping after the adjustment: flag the point with the largest test statistic above the critical value, or remove it and solve again until none is left (at least 4 points kept)</source>
            <translation>平差后的数据探测：标记检验统计量最大且超过临界值的点，或将其剔除后重新解算，直至没有此类点（至少保留 4 个点）</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="261" />
            <source>Data snooping</source>
            <translation>数据探测</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="265" />
            <source>automatic</source>
            <translation>自动</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="266" />
            <source>How many times longer than they are the residual vectors are drawn</source>
            <translation>残差矢量绘制时的放大倍数</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="267" />
            <source>Residual vectors ×</source>
            <translation>残差矢量放大 ×</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="204" />
            <source>Image size</source>
            <translation>影像尺寸</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="227" />
            <source>pyramid + collinearity adjustment</source>
            <translation>金字塔法 + 共线方程平差</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="227" />
            <source>pyramid method only</source>
            <translation>仅金字塔法</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="228" />
            <source>collinearity adjustment only</source>
            <translation>仅共线方程平差</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="238" />
            <source>degrees</source>
            <translation>度</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="238" />
            <source>radians</source>
            <translation>弧度</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="238" />
            <source>gon</source>
            <translation>百分度 (gon)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="243" />
            <source>cartesian (no CRS)</source>
            <translation>笛卡尔坐标（不用坐标参考系）</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="243" />
            <source>local ENU</source>
            <translation>局部东北天 (ENU)</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="244" />
            <source>map grid</source>
            <translation>地图格网</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="255" />
            <source>flag the suspect</source>
            <translation>标记可疑点</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="255" />
            <source>remove suspects one by one</source>
            <translation>逐个剔除可疑点</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="256" />
            <source>off</source>
            <translation>关闭</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="294" />
            <source>Camera: typed in</source>
            <translation>相机：手工输入</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="328" />
            <source>none (cartesian coordinates)</source>
            <translation>无（笛卡尔坐标）</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="403" />
            <source>{0}: enter the focal length</source>
            <translation>{0}：请输入焦距</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="406" />
            <source>{0}: enter the pixel size</source>
            <translation>{0}：请输入像素尺寸</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="400" />
            <source>{0}: not a number ({1})</source>
            <translation>{0}：不是数字（{1}）</translation>
        </message>
        <message>
            <location filename="../../plugin/inputs_widget.py" line="415" />
            <source>{0}: {1}</source>
            <translation>{0}：{1}</translation>
        </message>
        <message>
            <location filename="../../plugin/magnifier.py" line="34" />
            <source>Resect — magnifier</source>
            <translation>Resect — 放大镜</translation>
        </message>
        <message>
            <location filename="../../plugin/magnifier.py" line="120" />
            <source>×{0}  col {1:.2f}, row {2:.2f}</source>
            <translation>×{0}  列 {1:.2f}，行 {2:.2f}</translation>
        </message>
        <message>
            <location filename="../../plugin/map_ground.py" line="82" />
            <source>A ground point from the map needs its height: choose a DEM under “Heights from the DEM” (or click a control point)</source>
            <translation>从地图取地面点需要其高程：请在“高程取自 DEM”中选择 DEM（或点击控制点）</translation>
        </message>
        <message>
            <location filename="../../plugin/map_ground.py" line="90" />
            <source>The DEM {0} has no height at X {1:.3f}, Y {2:.3f} (outside it, or no data there)</source>
            <translation>DEM {0} 在 X {1:.3f}、Y {2:.3f} 处没有高程（在其范围之外，或该处无数据）</translation>
        </message>
        <message>
            <location filename="../../plugin/map_ground.py" line="87" />
            <source>No height from the DEM {0}: {1}</source>
            <translation>无法从 DEM {0} 取得高程：{1}</translation>
        </message>
        <message>
            <location filename="../../plugin/map_ground.py" line="77" />
            <source>The map point cannot be transformed to {0}: {1}</source>
            <translation>无法将地图点转换到 {0}：{1}</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="91" />
            <source>it is not a valid image point</source>
            <translation>它不是有效的像点</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="473" />
            <source>Monoplot points</source>
            <translation>单像测图：点</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="473" />
            <source>Monoplot lines</source>
            <translation>单像测图：线</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="473" />
            <source>Monoplot polygons</source>
            <translation>单像测图：面</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="496" />
            <source>New layer</source>
            <translation>新建图层</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="498" />
            <source>The layer the monoplotted features go into (of the drawn geometry type), or a new memory layer in the control's CRS</source>
            <translation>单像测图要素写入的图层（与所绘几何类型相同），或控制点坐标系下新建的内存图层</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="106" />
            <source>planimetric: no ellipsoid</source>
            <translation>平面量算：无椭球</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="152" />
            <source>Monoplot: solve the pose first</source>
            <translation>单像测图：请先解算姿态</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="154" />
            <source>Monoplot: choose the DEM layer</source>
            <translation>单像测图：请选择 DEM 图层</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="279" />
            <source>point</source>
            <translation>点</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="279" />
            <source>line</source>
            <translation>线</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="279" />
            <source>polygon</source>
            <translation>面</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="492" />
            <source>Monoplot into</source>
            <translation>单像测图写入</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="87" />
            <source>its ray passes above the horizon and never meets the DEM</source>
            <translation>其光线从地平线以上穿过，不与 DEM 相交</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="88" />
            <source>its ray leaves the DEM's extent before it meets the terrain</source>
            <translation>其光线在与地形相交之前离开了 DEM 范围</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="89" />
            <source>its ray runs into a no-data area of the DEM</source>
            <translation>其光线进入了 DEM 的无数据区</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="90" />
            <source>the camera is below the DEM's surface</source>
            <translation>相机位于 DEM 表面之下</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="167" />
            <source>choose the DEM layer</source>
            <translation>请选择 DEM 图层</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="177" />
            <source>solve the pose first</source>
            <translation>请先解算姿态</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="238" />
            <source>Monoplot: cannot create the new layer</source>
            <translation>单像测图：无法创建新图层</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="424" />
            <source>Monoplot: click the first vertex</source>
            <translation>单像测图：请点击第一个节点</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="105" />
            <source>on the ellipsoid {0}</source>
            <translation>椭球 {0} 上</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="108" />
            <source>area {0}, perimeter {1} ({2})</source>
            <translation>面积 {0}，周长 {1}（{2}）</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="111" />
            <source>length {0} ({1})</source>
            <translation>长度 {0}（{1}）</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="268" />
            <source>Monoplot: add a {0}</source>
            <translation>单像测图：添加{0}</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="410" />
            <source>Monoplot: {0} added to {1}{2}</source>
            <translation>单像测图：{0}已添加到 {1}{2}</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="427" />
            <source>Monoplot {0}: {1} vertices</source>
            <translation>单像测图{0}：{1} 个节点</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="428" />
            <source>last vertex Z {0:.2f} m, σ E/N/Z {1:.2f}/{2:.2f}/{3:.2f} m</source>
            <translation>最后节点 Z {0:.2f} m，σ 东/北/高 {1:.2f}/{2:.2f}/{3:.2f} m</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="253" />
            <source>Monoplot: the shape does not fit the geometry type of {0}</source>
            <translation>单像测图：该图形与 {0} 的几何类型不符</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="266" />
            <source>Monoplot: the layer {0} cannot be edited</source>
            <translation>单像测图：图层 {0} 不可编辑</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="271" />
            <source>Monoplot: the layer {0} refused the feature</source>
            <translation>单像测图：图层 {0} 拒绝了该要素</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="350" />
            <source>Monoplot: vertex {0} at pixel ({1:.1f}, {2:.1f}) refused: {3}</source>
            <translation>单像测图：像素 ({1:.1f}, {2:.1f}) 处的节点 {0} 被拒绝：{3}</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="377" />
            <source>Monoplot: the {0} was dropped</source>
            <translation>单像测图：已放弃该{0}</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="386" />
            <source>Monoplot: a {0} needs at least {1} vertices ({2} so far)</source>
            <translation>单像测图：{0}至少需要 {1} 个节点（目前 {2} 个）</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="397" />
            <source>Monoplot: vertex {0} no longer meets the DEM: {1}</source>
            <translation>单像测图：节点 {0} 不再与 DEM 相交：{1}</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="248" />
            <source>Monoplot: cannot transform the shape into the CRS of {0} ({1})</source>
            <translation>单像测图：无法将图形转换到 {0} 的坐标系（{1}）</translation>
        </message>
        <message>
            <location filename="../../plugin/monoplot_tool.py" line="346" />
            <source>Monoplot: {0}</source>
            <translation>单像测图：{0}</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="31" />
            <source>Orthorectify the image</source>
            <translation>影像正射纠正</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="38" />
            <source>DEM</source>
            <translation>数字高程模型（DEM）</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="45" />
            <source>Ground pixel</source>
            <translation>地面像元</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="49" />
            <source>GeoTIFF (*.tif *.tiff)</source>
            <translation>GeoTIFF 文件 (*.tif *.tiff)</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="51" />
            <source>Output</source>
            <translation>输出</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="95" />
            <source>Cancel</source>
            <translation>取消</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="69" />
            <source>Orthorectify: solve the pose first</source>
            <translation>正射纠正：请先解算位姿</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="90" />
            <source>Orthorectify: choose the output file</source>
            <translation>正射纠正：请选择输出文件</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="95" />
            <source>Orthorectifying {0}…</source>
            <translation>正在正射纠正 {0}…</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="126" />
            <source>Orthophoto written: {0} ({1} × {2} pixels of {3:.3g} m)</source>
            <translation>正射影像已写出：{0}（{1} × {2} 像元，像元大小 {3:.3g} 米）</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="93" />
            <source>{0}: choose the DEM layer</source>
            <translation>{0}：请选择 DEM 图层</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="120" />
            <source>{0}: written, but QGIS cannot open it</source>
            <translation>{0}：已写出，但 QGIS 无法打开</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="123" />
            <source>{0}: written, but it cannot be added to the project</source>
            <translation>{0}：已写出，但无法添加到工程中</translation>
        </message>
        <message>
            <location filename="../../plugin/ortho_action.py" line="112" />
            <source>{0}: orthorectification cancelled, nothing written</source>
            <translation>{0}：正射纠正已取消，未写入任何文件</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="128" />
            <source>Written to {0} (the pixels are untouched).</source>
            <translation>已写入 {0}（像素未改动）。</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="48" />
            <source>Save the report JSON</source>
            <translation>保存报告 JSON</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="49" />
            <source>JSON (*.json)</source>
            <translation>JSON (*.json)</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="125" />
            <source>Written again to {0}: the image already had this orientation (same values).</source>
            <translation>再次写入 {0}：影像中已有此外方位元素（数值相同）。</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="126" />
            <source>Written again to {0}: the orientation already in the image was replaced.</source>
            <translation>再次写入 {0}：影像中原有的外方位元素已被替换。</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="162" />
            <source>nothing</source>
            <translation>无</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="43" />
            <source>Report copied to the clipboard</source>
            <translation>报告已复制到剪贴板</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="56" />
            <source>Nothing solved yet</source>
            <translation>尚未解算</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="67" />
            <source>Solve first: there is no orientation to write</source>
            <translation>请先解算：没有可写入的外方位元素</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="59" />
            <source>Report written to {0}</source>
            <translation>报告已写入 {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="90" />
            <source>Metadata written: {0}</source>
            <translation>元数据已写入：{0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="88" />
            <source>written again, the same values as before: {0}</source>
            <translation>再次写入，数值与之前相同：{0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="89" />
            <source>written again, replacing the orientation that was there: {0}</source>
            <translation>再次写入，替换了原有的外方位元素：{0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="165" />
            <source>skipped: {0}</source>
            <translation>跳过：{0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="72" />
            <source>The metadata writer is not available: {0}</source>
            <translation>元数据写入模块不可用：{0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="81" />
            <source>Cannot write the metadata of {0}: {1}</source>
            <translation>无法写入 {0} 的元数据：{1}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="134" />
            <source>nothing written</source>
            <translation>未写入任何内容</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="138" />
            <source>Skipped:</source>
            <translation>跳过：</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="140" />
            <source>Original kept as {0}</source>
            <translation>原文件保留为 {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/outputs.py" line="143" />
            <source>Notes:</source>
            <translation>说明：</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="31" />
            <source>yes</source>
            <translation>是</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="31" />
            <source>no</source>
            <translation>否</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="31" />
            <source>check</source>
            <translation>检查点</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="242" />
            <source>Edit {0} of pair {1}</source>
            <translation>编辑点对 {1} 的 {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="277" />
            <source>(affected)</source>
            <translation>（受影响）</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="277" />
            <source>⚠ left out</source>
            <translation>⚠ 已剔除</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="277" />
            <source>⚠ removed</source>
            <translation>⚠ 已移除</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="278" />
            <source>⚠ disagrees</source>
            <translation>⚠ 不一致</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="287" />
            <source>The suspected gross error: the largest test statistic above the critical value</source>
            <translation>可疑粗差：超过临界值的最大检验统计量</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="288" />
            <source>Above the critical value only because another point's error spreads over the residuals: not flagged</source>
            <translation>仅因另一点的误差扩散到残差中而超过临界值：不予标记</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="290" />
            <source>Left out of the adjustment by the robust solve (RANSAC)</source>
            <translation>已被稳健解算（RANSAC）排除在平差之外</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="291" />
            <source>Removed by iterated data snooping</source>
            <translation>已被迭代数据探测移除</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="292" />
            <source>The robust solve finds a consistent pose without this point</source>
            <translation>稳健解算在去掉此点后得到一致的位姿</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="250" />
            <source>An id cannot be empty</source>
            <translation>编号不能为空</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="154" />
            <source>id</source>
            <translation>编号</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="154" />
            <source>col</source>
            <translation>列</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="154" />
            <source>row</source>
            <translation>行</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="154" />
            <source>use</source>
            <translation>使用</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="154" />
            <source>vx px</source>
            <translation>vx 像素</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="155" />
            <source>vy px</source>
            <translation>vy 像素</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="155" />
            <source>|v| px</source>
            <translation>|v| 像素</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="155" />
            <source>w / τ</source>
            <translation>w / τ 检验</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="157" />
            <source>Control point id (edit to link another control point)</source>
            <translation>控制点编号（修改即关联另一个控制点）</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="158" />
            <source>Image column in pixels (0 = left edge of the first pixel)</source>
            <translation>影像列坐标，像素（0 = 第一个像元的左边缘）</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="159" />
            <source>Image row in pixels (0 = top edge of the first pixel)</source>
            <translation>影像行坐标，像素（0 = 第一个像元的上边缘）</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="160" />
            <source>Ground X (easting) in the control layer's CRS</source>
            <translation>地面 X（东坐标），控制点图层的坐标参考系</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="161" />
            <source>Ground Y (northing) in the control layer's CRS</source>
            <translation>地面 Y（北坐标），控制点图层的坐标参考系</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="162" />
            <source>Ground height</source>
            <translation>地面高程</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="163" />
            <source>yes: control point; no: not used; check: check point (not adjusted)</source>
            <translation>是：控制点；否：不使用；检查点：不参与平差</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="164" />
            <source>Residual observed − computed along the photo x axis (right), pixels</source>
            <translation>沿像片 x 轴（向右）的残差 观测值 − 计算值，像素</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="165" />
            <source>Residual observed − computed along the photo y axis (up), pixels</source>
            <translation>沿像片 y 轴（向上）的残差 观测值 − 计算值，像素</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="166" />
            <source>Length of the residual vector, pixels</source>
            <translation>残差矢量长度，像素</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="167" />
            <source>Data snooping: the point's test statistic (τ per point, or the larger |w| of its coordinates); ⚠ marks the one suspect, the others above the critical value are only affected by it</source>
            <translation>数据探测：该点的检验统计量（逐点 τ，或其坐标中较大的 |w|）；⚠ 标记唯一的可疑点，其余超过临界值的点只是受其影响</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="268" />
            <source>{0} must be a finite number</source>
            <translation>{0} 必须是有限数值</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="298" />
            <source>{0} = {1:.2f}, critical value {2:.2f}</source>
            <translation>{0} = {1:.2f}，临界值 {2:.2f}</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="253" />
            <source>Point {0} is already paired</source>
            <translation>点 {0} 已配对</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="261" />
            <source>use must be yes, no or check, not {0!r}</source>
            <translation>“使用”须为 是、否 或 检查点，而不是 {0!r}</translation>
        </message>
        <message>
            <location filename="../../plugin/pair_model.py" line="266" />
            <source>{0} must be a number, not {1!r}</source>
            <translation>{0} 必须是数值，而不是 {1!r}</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="91" />
            <source>No control point near the click (the tool snaps to the control layer's points).</source>
            <translation>点击处附近没有控制点（该工具捕捉控制点图层中的点）。</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="124" />
            <source>Click the point on the image first</source>
            <translation>请先在影像上点击像点</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="132" />
            <source>Click a point on the image, then its control point on the map.</source>
            <translation>在影像上点击一个像点，然后在地图上点击对应的控制点。</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="146" />
            <source>Choose the control point layer first</source>
            <translation>请先选择控制点图层</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="62" />
            <source>Image point at col {0:.2f}, row {1:.2f}: now click its control point on the map (or the ground point itself anywhere on the map: Z from the DEM), or choose its id and press Link. Right-click cancels.</source>
            <translation>像点位于第 {0:.2f} 列、第 {1:.2f} 行：现在请在地图上点击对应的控制点（或在地图上任意位置直接点击该地面点：Z 取自 DEM），或选择其编号并按“关联”。右键取消。</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="88" />
            <source>Control point {0}: now click it on the image.</source>
            <translation>控制点 {0}：现在请在影像上点击它。</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="115" />
            <source>Pair {0} added from the map (Z {1:.3f} from the DEM). Click the next point on the image.</source>
            <translation>已从地图添加点对 {0}（Z {1:.3f} 取自 DEM）。请点击影像上的下一个点。</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="161" />
            <source>Pair {0} added. Click the next point on the image.</source>
            <translation>已添加点对 {0}。请在影像上点击下一个点。</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="155" />
            <source>Control point {0} has no Z: choose the Z field, or type Z in the table</source>
            <translation>控制点 {0} 没有 Z 值：请选择 Z 字段，或在表中输入 Z</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="169" />
            <source>Move pair {0}</source>
            <translation>移动点对 {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/picking.py" line="71" />
            <source>Point {0} is already paired: drag its marker to move it</source>
            <translation>点 {0} 已配对：拖动其标记即可移动</translation>
        </message>
        <message>
            <location filename="../../plugin/picking_aids.py" line="49" />
            <source>col {0:.2f}, row {1:.2f}</source>
            <translation>列 {0:.2f}，行 {1:.2f}</translation>
        </message>
        <message>
            <location filename="../../plugin/picking_aids.py" line="50" />
            <source>col {0:.2f}, row {1:.2f} (outside the image)</source>
            <translation>列 {0:.2f}，行 {1:.2f}（影像之外）</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="65" />
            <source>Cannot add the fields of {0}</source>
            <translation>无法添加 {0} 的字段</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="94" />
            <source>Resect camera</source>
            <translation>Resect 相机</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="99" />
            <source>Resect footprint</source>
            <translation>Resect 影像覆盖范围</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="115" />
            <source>Cannot update the layer {0}: {1}</source>
            <translation>无法更新图层 {0}：{1}</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="116" />
            <source>not editable</source>
            <translation>不可编辑</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="103" />
            <source>Cannot add the layer {0}</source>
            <translation>无法添加图层 {0}</translation>
        </message>
        <message>
            <location filename="../../plugin/pose_layers.py" line="136" />
            <source>No footprint: {0}</source>
            <translation>无覆盖范围：{0}</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/base.py" line="29" />
            <source>&lt;h3&gt;Conventions&lt;/h3&gt;&lt;ul&gt;&lt;li&gt;&lt;b&gt;Pixel&lt;/b&gt; (col, row): origin at the &lt;i&gt;top-left corner&lt;/i&gt; of the top-left pixel (GDAL's convention; the first pixel's centre is 0.5, 0.5).&lt;/li&gt;&lt;li&gt;&lt;b&gt;Photo&lt;/b&gt; (x, y) in mm: &lt;i&gt;x right, y up&lt;/i&gt;, origin at the image centre (digital) or the fiducial centre (scanned film); x = (col − W/2)·px, y = (H/2 − row)·py. The principal point (x0, y0) is given in the same system.&lt;/li&gt;&lt;li&gt;The image vector of a point is (x − x0, y − y0, −f): the camera looks along its −z axis.&lt;/li&gt;&lt;li&gt;&lt;b&gt;R&lt;/b&gt; = [[a1, a2, a3], [b1, b2, b3], [c1, c2, c3]] &lt;i&gt;maps image vectors to ground directions&lt;/i&gt;: (X − Xs, Y − Ys, Z − Zs) = λ·R·(x − x0, y − y0, −f); camera coordinates of a ground point are Rᵀ·(P − C).&lt;/li&gt;&lt;li&gt;&lt;b&gt;pok&lt;/b&gt; (φ-ω-κ, the textbooks' and the pyramid paper's): R = Rφ·Rω·Rκ, φ about y (Rφ = [[cos φ, 0, −sin φ], [0, 1, 0], [sin φ, 0, cos φ]]), ω about x, κ about z; tan φ = −a3/c3, sin ω = −b3, tan κ = b1/b2.&lt;/li&gt;&lt;li&gt;&lt;b&gt;opk&lt;/b&gt; (ω-φ-κ, PATB / Pix4D / OpenDroneMap): R = Rx(ω)·Ry(φ)·Rz(κ), all counter-clockwise; ω = atan2(−R23, R33), φ = asin(R13), κ = atan2(−R12, R11).&lt;/li&gt;&lt;li&gt;Residuals v = observed − computed, photo mm. Ground X, Y, Z in the CRS's easting/longitude-first order.&lt;/li&gt;&lt;/ul&gt;</source>
            <translation>&lt;h3&gt;约定&lt;/h3&gt;&lt;ul&gt;&lt;li&gt;&lt;b&gt;像素坐标&lt;/b&gt; (col, row)：原点位于左上角像素的&lt;i&gt;左上角&lt;/i&gt;（GDAL 的约定；第一个像素的中心为 0.5, 0.5）。&lt;/li&gt;&lt;li&gt;&lt;b&gt;像片坐标&lt;/b&gt; (x, y)，单位 mm：&lt;i&gt;x 向右，y 向上&lt;/i&gt;，原点位于影像中心（数码影像）或框标中心（扫描胶片）；x = (col − W/2)·px，y = (H/2 − row)·py。像主点 (x0, y0) 也在该坐标系中给出。&lt;/li&gt;&lt;li&gt;点的像方向量为 (x − x0, y − y0, −f)：相机沿其 −z 轴方向摄影。&lt;/li&gt;&lt;li&gt;&lt;b&gt;R&lt;/b&gt; = [[a1, a2, a3], [b1, b2, b3], [c1, c2, c3]] &lt;i&gt;将像方向量变换为地面方向&lt;/i&gt;：(X − Xs, Y − Ys, Z − Zs) = λ·R·(x − x0, y − y0, −f)；地面点的相机坐标为 Rᵀ·(P − C)。&lt;/li&gt;&lt;li&gt;&lt;b&gt;pok&lt;/b&gt;（φ-ω-κ，教科书及金字塔法论文采用）：R = Rφ·Rω·Rκ，φ 绕 y 轴（Rφ = [[cos φ, 0, −sin φ], [0, 1, 0], [sin φ, 0, cos φ]]），ω 绕 x 轴，κ 绕 z 轴；tan φ = −a3/c3，sin ω = −b3，tan κ = b1/b2。&lt;/li&gt;&lt;li&gt;&lt;b&gt;opk&lt;/b&gt;（ω-φ-κ，PATB / Pix4D / OpenDroneMap 采用）：R = Rx(ω)·Ry(φ)·Rz(κ)，均为逆时针旋转；ω = atan2(−R23, R33)，φ = asin(R13)，κ = atan2(−R12, R11)。&lt;/li&gt;&lt;li&gt;残差 v = 观测值 − 计算值，像片坐标，单位 mm。地面坐标 X, Y, Z 按坐标参考系的东坐标/经度在前的顺序给出。&lt;/li&gt;&lt;/ul&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/base.py" line="130" />
            <source>Space resection</source>
            <translation>空间后方交会</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="31" />
            <source>Export exterior orientations</source>
            <translation>导出外方位元素</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="38" />
            <source>Collects the exterior orientations of many Resect report JSON files (one per image, e.g. from a batch run of &lt;i&gt;Space resection from control points&lt;/i&gt;) into one file, as &lt;code&gt;resect export&lt;/code&gt; does. Formats: &lt;b&gt;geotxt&lt;/b&gt; (OpenDroneMap's image geolocation file: X Y Z in the reports' CRS, Pix4D yaw/pitch/roll, accuracies), &lt;b&gt;metashape&lt;/b&gt; (Agisoft Metashape reference CSV; angles opk = ω, φ, κ of R = Rx(ω)·Ry(φ)·Rz(κ) to the CRS grid, or ypr relative to East-North-Up), &lt;b&gt;geopose&lt;/b&gt; (OGC GeoPose Basic-YPR, WGS 84), &lt;b&gt;stac&lt;/b&gt; (STAC Items with the perspective-imagery extension; its rotation matrix is Rᵀ). All reports of a block must share one CRS; the image name is the report's &lt;code&gt;image&lt;/code&gt; key, else the report file's name without .json.&lt;br&gt;</source>
            <translation>将多个 Resect 报告 JSON 文件（每张影像一个，例如批量运行 &lt;i&gt;由控制点进行空间后方交会&lt;/i&gt; 得到的）中的外方位元素汇总到一个文件中，与 &lt;code&gt;resect export&lt;/code&gt; 的功能相同。格式：&lt;b&gt;geotxt&lt;/b&gt;（OpenDroneMap 的影像地理定位文件：X Y Z 采用报告的坐标参考系，Pix4D 定义的 yaw/pitch/roll，以及精度），&lt;b&gt;metashape&lt;/b&gt;（Agisoft Metashape 参考数据 CSV；角度 opk 为 R = Rx(ω)·Ry(φ)·Rz(κ) 相对于坐标参考系格网的 ω, φ, κ，ypr 则相对于东北天 (East-North-Up)），&lt;b&gt;geopose&lt;/b&gt;（OGC GeoPose Basic-YPR，WGS 84），&lt;b&gt;stac&lt;/b&gt;（带 perspective-imagery 扩展的 STAC Item；其中的旋转矩阵为 Rᵀ）。同一区域网的所有报告必须采用同一坐标参考系；影像名取报告中的 &lt;code&gt;image&lt;/code&gt; 键，若无则取报告文件名（去掉 .json）。&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="34" />
            <source>photogrammetry,exterior orientation,export,opendronemap,geo.txt,metashape,geopose,stac</source>
            <translation>photogrammetry,exterior orientation,export,opendronemap,geo.txt,metashape,geopose,stac,摄影测量,外方位元素,导出</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="51" />
            <source>Reports (JSON)</source>
            <translation>报告 (JSON)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="52" />
            <source>Format</source>
            <translation>格式</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="54" />
            <source>Metashape angles (opk or ypr; default opk)</source>
            <translation>Metashape 角度（opk 或 ypr；默认 opk）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="58" />
            <source>Output file</source>
            <translation>输出文件</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/export_algorithm.py" line="92" />
            <source>{} orientations exported as {} to {}</source>
            <translation>{} 个外方位元素已按 {} 格式导出到 {}</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="45" />
            <source>Image footprint on the ground</source>
            <translation>影像在地面上的覆盖范围</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="71" />
            <source>Border points per side</source>
            <translation>每条边的边界点数</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="74" />
            <source>Without a DEM: cut rays at this distance (m; empty: 50 × the camera's height above the surface)</source>
            <translation>无 DEM 时：在此距离处截断光线（m；留空：相机高出该面高度的 50 倍）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="48" />
            <source>photogrammetry,footprint,coverage,camera position,dem,exterior orientation</source>
            <translation>photogrammetry,footprint,coverage,camera position,dem,exterior orientation,摄影测量,覆盖范围,相机位置,外方位元素</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="51" />
            <source>The polygon where the rays of the image border meet the DEM — or, without a DEM, the level surface Z = HEIGHT of the report's CRS (default the control's mean height, from the report) — and the projection centre, as &lt;code&gt;resect footprint&lt;/code&gt; does, in the report's CRS.&lt;br&gt;SAMPLES border points per side, corners included, in the order top, right, bottom, left. With a DEM a border ray that misses it (above the horizon, past its edge) gives the point where its track leaves the DEM's extent: the footprint reaches the edge of what the DEM knows. Without a DEM a ray that does not come down to the surface within MAX_DISTANCE (default 50 times the camera's height above it) is cut there.&lt;br&gt;&lt;b&gt;Outputs&lt;/b&gt;: the footprint (PolygonZ: image, surface, vertices, cut_at_dem_edge, cut_at_distance) and the camera (PointZ: image, X, Y, Z).&lt;br&gt;</source>
            <translation>影像边界的光线与 DEM 相交所成的多边形——无 DEM 时为报告坐标参考系中的水准面 Z = HEIGHT（默认取控制点的平均高程，取自报告）——以及摄影中心，与 &lt;code&gt;resect footprint&lt;/code&gt; 的功能相同，采用报告的坐标参考系。&lt;br&gt;每条边 SAMPLES 个边界点（含角点），顺序为上、右、下、左。有 DEM 时，未与 DEM 相交的边界光线（高于地平线或越过其边缘）取其轨迹离开 DEM 范围处的点：覆盖范围止于 DEM 所知的边缘。无 DEM 时，在 MAX_DISTANCE（默认为相机高出该面高度的 50 倍）内未落到该面上的光线在此处截断。&lt;br&gt;&lt;b&gt;输出&lt;/b&gt;：覆盖范围（PolygonZ：image, surface, vertices, cut_at_dem_edge, cut_at_distance）和相机（PointZ：image, X, Y, Z）。&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="69" />
            <source>Without a DEM: the ground's height Z (empty: the control's mean height)</source>
            <translation>无 DEM 时：地面高程 Z（留空：控制点的平均高程）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="80" />
            <source>Footprint</source>
            <translation>覆盖范围</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="83" />
            <source>Camera position</source>
            <translation>相机位置</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/footprint_algorithm.py" line="148" />
            <source>footprint on {}: {} vertices, {} cut at the DEM's edge, {} cut at the distance</source>
            <translation>{} 上的覆盖范围：{} 个顶点，{} 个在 DEM 边缘截断，{} 个在距离处截断</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="70" />
            <source>Write exterior orientation to image metadata</source>
            <translation>将外方位元素写入影像元数据</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="76" />
            <source>Writes the exterior orientation of a Resect report JSON (from &lt;i&gt;Space resection from control points&lt;/i&gt; or &lt;code&gt;resect solve --format json&lt;/code&gt;) into the image's metadata without touching its pixels, as &lt;code&gt;resect write-metadata&lt;/code&gt; does: the GDAL &lt;code&gt;EXTERIOR_ORIENTATION&lt;/code&gt; domain (in a GeoTIFF, else the .aux.xml sidecar), XMP (the Resect namespace and, with a CRS, Pix4D's &lt;code&gt;Camera:&lt;/code&gt;) and, with a CRS, EXIF GPS. Nothing is changed when anything fails. &lt;b&gt;Parts&lt;/b&gt;: a subset of gdal, xmp, exif (none chosen: all). The position is the report's, in its CRS; R and the angles keep the report's convention and unit; yaw/pitch/roll are relative to East-North-Up.&lt;br&gt;</source>
            <translation>将 Resect 报告 JSON（来自 &lt;i&gt;由控制点进行空间后方交会&lt;/i&gt; 或 &lt;code&gt;resect solve --format json&lt;/code&gt;）中的外方位元素写入影像元数据，不改动像素，与 &lt;code&gt;resect write-metadata&lt;/code&gt; 的功能相同：GDAL &lt;code&gt;EXTERIOR_ORIENTATION&lt;/code&gt; 元数据域（GeoTIFF 写入文件本身，其他格式写入 .aux.xml 附属文件）、XMP（Resect 命名空间；有坐标参考系时还写入 Pix4D 的 &lt;code&gt;Camera:&lt;/code&gt;），以及有坐标参考系时的 EXIF GPS。任何一步失败都不做任何更改。&lt;b&gt;写入部分&lt;/b&gt;：gdal、xmp、exif 的子集（不选：全部）。位置取自报告，采用报告的坐标参考系；R 和角度沿用报告的转角系统和单位；yaw/pitch/roll 相对于东北天 (East-North-Up)。&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="73" />
            <source>photogrammetry,exterior orientation,metadata,xmp,exif,gdal,pix4d</source>
            <translation>photogrammetry,exterior orientation,metadata,xmp,exif,gdal,pix4d,摄影测量,外方位元素,元数据</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="88" />
            <source>Report (JSON)</source>
            <translation>报告 (JSON)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="90" />
            <source>Parts (none: all)</source>
            <translation>写入部分（不选：全部）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="92" />
            <source>Keep the original as IMAGE.orig</source>
            <translation>将原文件保留为 IMAGE.orig</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="94" />
            <source>Image written</source>
            <translation>已写入的影像</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="95" />
            <source>Summary (JSON)</source>
            <translation>摘要 (JSON)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="50" />
            <source>{}: written to {} ({})</source>
            <translation>{}：已写入 {}（{}）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="53" />
            <source>{}: skipped ({})</source>
            <translation>{}：已跳过（{}）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/metadata_algorithm.py" line="57" />
            <source>original kept as {}</source>
            <translation>原文件保留为 {}</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="47" />
            <source>Monoplot image points on a DEM</source>
            <translation>在 DEM 上单像测图（像点）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="75" />
            <source>Point id field</source>
            <translation>点号字段</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="75" />
            <source>Image col (px) or x (mm) field</source>
            <translation>像点列 (像素) 或 x (mm) 字段</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="76" />
            <source>Image row (px) or y (mm) field</source>
            <translation>像点行 (像素) 或 y (mm) 字段</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="50" />
            <source>photogrammetry,monoplotting,dem,ray,intersection,oblique,image to ground</source>
            <translation>photogrammetry,monoplotting,dem,ray,intersection,oblique,image to ground,摄影测量,单像测图,光线,交会,倾斜影像</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="53" />
            <source>Intersects the ray of each image point with a DEM through a solved pose — the first point where the ray meets the terrain — as &lt;code&gt;resect monoplot&lt;/code&gt; does, with its precision propagated from the pose's covariance and the DEM's stated accuracy.&lt;br&gt;&lt;b&gt;Image points&lt;/b&gt;: a table or point layer (a CSV file opens as one) with pixel col, row or photo x, y (mm) fields (found by name when left empty; IMAGE_UNIT px or mm when the names do not say), or, with IMAGE_UNIT &lt;i&gt;geometry&lt;/i&gt;, points digitised on the photo opened in QGIS without georeferencing: QGIS shows such a raster one unit a pixel with the rows going down, so a point at (x, y) is pixel (col, row) = (x, −y).&lt;br&gt;&lt;b&gt;Output&lt;/b&gt;: one PointZ feature per image point, in the report's CRS: id, the image coordinates (col, row or photo_x, photo_y), X, Y, Z, &lt;i&gt;status&lt;/i&gt;, sX, sY, sZ (1σ in metres along East, North, Up at the point; along the CRS's axes for a grid or Cartesian report) and the distance from the projection centre. Status: &lt;b&gt;ok&lt;/b&gt;; &lt;b&gt;above_horizon&lt;/b&gt; (the ray climbs away from the DEM); &lt;b&gt;off_dem&lt;/b&gt; (it leaves the DEM's extent first); &lt;b&gt;no_data&lt;/b&gt; (it goes into a no-data hole); &lt;b&gt;below_dem&lt;/b&gt; (the camera is below the surface); &lt;b&gt;invalid&lt;/b&gt;. Points without a hit have no geometry.&lt;br&gt;</source>
            <translation>通过已解算的位姿将每个像点的光线与 DEM 求交——光线首次与地形相交之点——与 &lt;code&gt;resect monoplot&lt;/code&gt; 的功能相同，其精度由位姿的协方差和 DEM 标称精度传播而来。&lt;br&gt;&lt;b&gt;像点&lt;/b&gt;：表或点图层（CSV 文件可作为表打开），含像素 col, row 或像片 x, y (mm) 字段（留空时按字段名识别；字段名无法判断时用 IMAGE_UNIT px 或 mm 指定）；或者当 IMAGE_UNIT 为 &lt;i&gt;geometry&lt;/i&gt; 时，为在 QGIS 中未经地理配准打开的像片上数字化的点：QGIS 以每像素一个单位、行向下的方式显示此类栅格，因此位于 (x, y) 的点即像素 (col, row) = (x, −y)。&lt;br&gt;&lt;b&gt;输出&lt;/b&gt;：每个像点一个 PointZ 要素，采用报告的坐标参考系：id、像点坐标（col, row 或 photo_x, photo_y）、X, Y, Z、&lt;i&gt;status&lt;/i&gt;、sX, sY, sZ（该点处沿东、北、天方向的 1σ，单位为米；grid 或笛卡尔报告则沿坐标参考系的坐标轴）以及距摄影中心的距离。状态：&lt;b&gt;ok&lt;/b&gt;；&lt;b&gt;above_horizon&lt;/b&gt;（光线向上远离 DEM）；&lt;b&gt;off_dem&lt;/b&gt;（光线先离开 DEM 范围）；&lt;b&gt;no_data&lt;/b&gt;（光线进入无数据空洞）；&lt;b&gt;below_dem&lt;/b&gt;（相机位于地表之下）；&lt;b&gt;invalid&lt;/b&gt;。未相交的点没有几何。&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="74" />
            <source>Image points (table or point layer)</source>
            <translation>像点（表或点图层）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="81" />
            <source>Image coordinates (auto: from the field names; geometry: points on the unreferenced photo)</source>
            <translation>像点坐标（自动：根据字段名；geometry：未配准像片上的点）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="86" />
            <source>Ground points</source>
            <translation>地面点</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="87" />
            <source>Points on the DEM</source>
            <translation>DEM 上的点数</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/monoplot_algorithm.py" line="136" />
            <source>{} of {} points on the DEM{}</source>
            <translation>{} 个点落在 DEM 上（共 {} 个）{}</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="62" />
            <source>GeoTIFF compression</source>
            <translation>GeoTIFF 压缩方式</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="38" />
            <source>photogrammetry,orthophoto,orthorectification,dem,oblique,cog,geotiff</source>
            <translation>photogrammetry,orthophoto,orthorectification,dem,oblique,cog,geotiff,摄影测量,正射影像,正射纠正,倾斜影像</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="41" />
            <source>Resamples the raw image onto a map grid of the report's CRS through the DEM and the solved pose, as &lt;code&gt;resect ortho&lt;/code&gt; does: a Cloud-Optimised GeoTIFF (tiled, compressed, with overviews) holding the image's bands plus a last band, &lt;b&gt;1&lt;/b&gt; = ground seen in the image, &lt;b&gt;2&lt;/b&gt; = ground hidden behind terrain (occluded: never filled with the pixels of the hill in front of it), no data outside the image or the DEM. Each map pixel's source pixel is computed exactly (collinearity, distortion); Resect's own compiled kernel interpolates the image bilinearly at those points (GDAL reads the image and writes the COG).&lt;br&gt;&lt;b&gt;Image&lt;/b&gt;: the raw photo the report's pose belongs to (its size must be the camera's). &lt;b&gt;Resolution&lt;/b&gt;: the ground pixel in metres; empty: the image's median ground sampling distance, coarser where the map would exceed twice the image's pixel count.&lt;br&gt;</source>
            <translation>通过 DEM 和已解算的位姿将原始影像重采样到报告坐标参考系的地图格网上，与 &lt;code&gt;resect ortho&lt;/code&gt; 的功能相同：输出云优化 GeoTIFF（分块、压缩、带金字塔），包含影像的各波段以及最后一个波段：&lt;b&gt;1&lt;/b&gt; = 影像中可见的地面，&lt;b&gt;2&lt;/b&gt; = 被地形遮挡的地面（被遮挡处绝不会填入前方山体的像素），影像或 DEM 以外为无数据。每个地图像素对应的源像素均精确计算（共线方程、畸变）；由 Resect 自身的编译内核在这些点上对影像进行双线性插值（GDAL 负责读取影像并写出 COG）。&lt;br&gt;&lt;b&gt;影像&lt;/b&gt;：报告位姿所属的原始像片（尺寸须与相机一致）。&lt;b&gt;分辨率&lt;/b&gt;：地面像素大小（米）；留空：影像的地面采样距离中值，若地图超过影像像素数的两倍则相应放粗。&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="56" />
            <source>Image (the raw photo)</source>
            <translation>影像（原始像片）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="60" />
            <source>Ground pixel (m; empty: the image's ground sampling distance)</source>
            <translation>地面像素（m；留空：影像的地面采样距离）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="67" />
            <source>Orthophoto</source>
            <translation>正射影像</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="68" />
            <source>Columns</source>
            <translation>列数</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="68" />
            <source>Rows</source>
            <translation>行数</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="69" />
            <source>Ground pixel (m)</source>
            <translation>地面像素 (m)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="69" />
            <source>Map pixels seen</source>
            <translation>可见的地图像素</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="70" />
            <source>Map pixels hidden behind terrain</source>
            <translation>被地形遮挡的地图像素</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/ortho_algorithm.py" line="113" />
            <source>wrote {}: {} × {} pixels of {} m, {} seen, {} hidden behind terrain</source>
            <translation>已写入 {}：{} × {} 像素，每像素 {} m，{} 可见，{} 被地形遮挡</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="44" />
            <source>&lt;h3&gt;Coordinates and heights&lt;/h3&gt;&lt;ul&gt;&lt;li&gt;&lt;b&gt;Report&lt;/b&gt;: the JSON of &lt;i&gt;Space resection from control points&lt;/i&gt; or &lt;code&gt;resect solve --format json&lt;/code&gt;. Ground coordinates are in the &lt;i&gt;report's CRS&lt;/i&gt; (easting/longitude first); outputs are written in it.&lt;/li&gt;&lt;li&gt;&lt;b&gt;Heights&lt;/b&gt; are in the report's height system: ellipsoidal for a 2-D or 3-D CRS (as the solve took them), gravity-related for a compound CRS (e.g. EPSG:32632+5773).&lt;/li&gt;&lt;li&gt;&lt;b&gt;DEM&lt;/b&gt;: any raster GDAL reads, in any CRS, one band of heights at the pixel centres, bilinear between them. Its heights are converted to the report's height system through PROJ when its CRS says which they are (a compound or 3-D CRS; a missing geoid grid is an error); a 2-D CRS says nothing, and its heights are then taken to be in the report's system (the log says so). &lt;i&gt;DEM CRS&lt;/i&gt; overrides the file's own.&lt;/li&gt;&lt;li&gt;&lt;b&gt;Pixels&lt;/b&gt; (col, row) are in the raw image, lens distortion included.&lt;/li&gt;&lt;/ul&gt;</source>
            <translation>&lt;h3&gt;坐标与高程&lt;/h3&gt;&lt;ul&gt;&lt;li&gt;&lt;b&gt;报告&lt;/b&gt;：&lt;i&gt;由控制点进行空间后方交会&lt;/i&gt; 或 &lt;code&gt;resect solve --format json&lt;/code&gt; 输出的 JSON。地面坐标采用&lt;i&gt;报告的坐标参考系&lt;/i&gt;（东坐标/经度在前）；输出也采用该坐标参考系。&lt;/li&gt;&lt;li&gt;&lt;b&gt;高程&lt;/b&gt;采用报告的高程系统：二维或三维坐标参考系为椭球高（与解算时相同），复合坐标参考系为正常高/正高（例如 EPSG:32632+5773）。&lt;/li&gt;&lt;li&gt;&lt;b&gt;DEM&lt;/b&gt;：GDAL 可读的任意栅格，任意坐标参考系，一个波段存放像元中心处的高程，其间双线性内插。当其坐标参考系说明了高程类型时（复合或三维坐标参考系；缺少大地水准面格网时报错），其高程经 PROJ 转换到报告的高程系统；二维坐标参考系未说明高程类型，此时其高程视为采用报告的高程系统（日志中会说明）。&lt;i&gt;DEM 坐标参考系&lt;/i&gt; 可覆盖文件自身的坐标参考系。&lt;/li&gt;&lt;li&gt;&lt;b&gt;像素&lt;/b&gt; (col, row) 指原始影像上的像素，包含镜头畸变。&lt;/li&gt;&lt;/ul&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="86" />
            <source>Image and ground</source>
            <translation>影像与地面</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="107" />
            <source>DEM (heights; empty: the level surface below)</source>
            <translation>DEM（高程；留空：使用下方的水准面）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="107" />
            <source>DEM (heights)</source>
            <translation>DEM（高程）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="94" />
            <source>Report (JSON from Space resection or resect solve)</source>
            <translation>报告（空间后方交会或 resect solve 输出的 JSON）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="109" />
            <source>DEM band</source>
            <translation>DEM 波段</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="112" />
            <source>DEM CRS (overrides the file's; a compound CRS states its heights' datum)</source>
            <translation>DEM 坐标参考系（覆盖文件自身的；复合坐标参考系可说明其高程基准）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="116" />
            <source>DEM vertical accuracy (1σ, m; empty: not stated)</source>
            <translation>DEM 高程精度（1σ，m；留空：未说明）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/pose_use.py" line="165" />
            <source>DEM {}: {} × {} posts</source>
            <translation>DEM {}：{} × {} 个格网点</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="36" />
            <source>Project ground points into the image</source>
            <translation>将地面点投影到影像</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="61" />
            <source>Ground X field (empty: point geometry)</source>
            <translation>地面 X 字段（留空：点几何）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="62" />
            <source>Ground Y field (empty: point geometry)</source>
            <translation>地面 Y 字段（留空：点几何）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="63" />
            <source>Ground Z field (empty: geometry Z or a Z field)</source>
            <translation>地面 Z 字段（留空：几何 Z 值或 Z 字段）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="39" />
            <source>photogrammetry,projection,collinearity,image,pixel,exterior orientation</source>
            <translation>photogrammetry,projection,collinearity,image,pixel,exterior orientation,摄影测量,投影,共线方程,影像,像素,外方位元素</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="42" />
            <source>Projects ground points into the raw image through a solved pose (the collinearity equations, lens distortion applied), as &lt;code&gt;resect project&lt;/code&gt; does.&lt;br&gt;&lt;b&gt;Ground points&lt;/b&gt;: a point layer or a table (a CSV file opens as one). Fields left empty are found by name: id; X, Y (also E/N, easting/northing); Z (also h, height, elevation). On a point layer X, Y come from the geometry — reprojected to the report's CRS when the layer is in another (Z is kept as it is: give it in the report's height system) — and Z from the geometry's Z, else a Z field. A table's X, Y, Z are in the report's CRS.&lt;br&gt;&lt;b&gt;Output&lt;/b&gt;: one PointZ feature per ground point, in the report's CRS: id, X, Y, Z, the pixel col, row, &lt;i&gt;status&lt;/i&gt; and depth (the distance along the optical axis). Status: &lt;b&gt;ok&lt;/b&gt; (in the image), &lt;b&gt;behind_camera&lt;/b&gt; (col, row empty), &lt;b&gt;outside_image&lt;/b&gt; (in front of the camera, outside the frame, or where the distortion cannot be inverted).&lt;br&gt;</source>
            <translation>通过已解算的位姿将地面点投影到原始影像上（共线方程，计入镜头畸变），与 &lt;code&gt;resect project&lt;/code&gt; 的功能相同。&lt;br&gt;&lt;b&gt;地面点&lt;/b&gt;：点图层或表（CSV 文件可作为表打开）。留空的字段按字段名识别：id；X, Y（也可为 E/N、easting/northing）；Z（也可为 h、height、elevation）。对于点图层，X, Y 取自几何——图层采用其他坐标参考系时重投影到报告的坐标参考系（Z 保持不变：请按报告的高程系统给出）——Z 取几何的 Z 值，若无则取 Z 字段。表中的 X, Y, Z 采用报告的坐标参考系。&lt;br&gt;&lt;b&gt;输出&lt;/b&gt;：每个地面点一个 PointZ 要素，采用报告的坐标参考系：id、X, Y, Z、像素 col, row、&lt;i&gt;status&lt;/i&gt; 和 depth（沿光轴的距离）。状态：&lt;b&gt;ok&lt;/b&gt;（位于影像内），&lt;b&gt;behind_camera&lt;/b&gt;（col, row 为空），&lt;b&gt;outside_image&lt;/b&gt;（位于相机前方但在像幅之外，或该处畸变无法反算）。&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="60" />
            <source>Ground points (point layer or table)</source>
            <translation>地面点（点图层或表）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="68" />
            <source>Image points</source>
            <translation>像点</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="69" />
            <source>Points in the image</source>
            <translation>影像内的点数</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="86" />
            <source>X, Y reprojected from {} to the report's CRS {}; Z as given</source>
            <translation>X, Y 已由 {} 重投影到报告的坐标参考系 {}；Z 保持不变</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/project_algorithm.py" line="120" />
            <source>{} of {} points in the image, {} behind the camera, {} outside it</source>
            <translation>{} 个点位于影像内（共 {} 个），{} 个在相机后方，{} 个在影像外</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/provider.py" line="38" />
            <source>Resect — space resection {}</source>
            <translation>Resect — 空间后方交会 {}</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="126" />
            <source>Space resection from control points</source>
            <translation>由控制点进行空间后方交会</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="133" />
            <source>Computes the exterior orientation of one frame image — the projection centre (Xs, Ys, Zs) and the attitude — from ground control points measured in it: the pyramid method with redundant control points (Guan, Cheng &amp; Lü 2007) refined by the collinearity adjustment, as &lt;code&gt;resect solve&lt;/code&gt; does.&lt;br&gt;&lt;b&gt;Control points&lt;/b&gt;: a point layer or a table (a CSV opened as delimited text, a GeoPackage table or point layer) with one row per point, or a GCP CSV file (CONTROL_FILE, read as &lt;code&gt;resect solve&lt;/code&gt; reads it). Fields left empty are found by name: id; photo x, y (mm) or col, row (pixels); X, Y, Z; use (1/0, yes/no or check); σ columns sx, sy, sX, sY, sZ. On a point layer X, Y default to the geometry and Z to the geometry's Z (else a Z field).&lt;br&gt;&lt;b&gt;Camera&lt;/b&gt;: a camera JSON and/or the single values (which override the JSON).&lt;br&gt;&lt;b&gt;Frame&lt;/b&gt;: auto solves in a local East-North-Up frame when the control has a geographic, projected or compound CRS (the layer's, or CRS for a table) and takes the coordinates as Cartesian otherwise; local and grid need a CRS; cartesian takes the coordinates as they are (no CRS is passed).&lt;br&gt;&lt;b&gt;Gross errors&lt;/b&gt;: ROBUST runs RANSAC with P3P first (its outliers are named and left out); SNOOP flag names the point with the largest w-test above the critical value, iterate removes it and re-solves.&lt;br&gt;&lt;b&gt;Outputs&lt;/b&gt;: the report JSON (equal to &lt;code&gt;resect solve --format json&lt;/code&gt;); a point layer of the residuals, one PointZ feature per control point in its CRS (id, use, X, Y, Z, vx, vy, |v| = v in photo mm, v_px, Baarda's w-tests wx, wy); a PointZ layer with the projection centre, the six elements and their σ (std_…), σ0, and with a CRS the WGS 84 position and yaw/pitch/roll; optionally the orientation written into an image's metadata (as &lt;i&gt;Write exterior orientation to image metadata&lt;/i&gt;).&lt;br&gt;Angles: &lt;b&gt;pok&lt;/b&gt; = φ-ω-κ or &lt;b&gt;opk&lt;/b&gt; = ω-φ-κ, in deg, rad or gon.&lt;br&gt;</source>
            <translation>由影像上量测的地面控制点计算单张框幅式影像的外方位元素——摄影中心 (Xs, Ys, Zs) 及姿态：先用顾及多余控制点的金字塔法（Guan, Cheng &amp; Lü 2007）求解，再经共线方程平差精化，与 &lt;code&gt;resect solve&lt;/code&gt; 的功能相同。&lt;br&gt;&lt;b&gt;控制点&lt;/b&gt;：点图层或表（以分隔文本方式打开的 CSV、GeoPackage 表或点图层），每个点一行；或控制点 CSV 文件（CONTROL_FILE，按 &lt;code&gt;resect solve&lt;/code&gt; 的方式读取）。留空的字段按字段名自动识别：id；像片坐标 x, y (mm) 或 col, row（像素）；X, Y, Z；use（1/0、yes/no 或 check）；σ 列 sx, sy, sX, sY, sZ。对于点图层，X, Y 默认取自几何，Z 默认取几何的 Z 值（若无则取 Z 字段）。&lt;br&gt;&lt;b&gt;相机&lt;/b&gt;：相机 JSON 和/或单项数值（单项数值优先于 JSON）。&lt;br&gt;&lt;b&gt;解算坐标系&lt;/b&gt;：auto 在控制点具有地理、投影或复合坐标参考系（图层的坐标参考系，对表而言则为 CRS 参数）时在局部东北天 (East-North-Up) 坐标系中解算，否则将坐标视为笛卡尔坐标；local 和 grid 需要坐标参考系；cartesian 按原样使用坐标（不传入坐标参考系）。&lt;br&gt;&lt;b&gt;粗差&lt;/b&gt;：ROBUST 先运行 RANSAC + P3P（列出其识别的粗差点并剔除）；SNOOP 取 flag 时指出 w 检验值超过临界值且最大的点，取 iterate 时剔除该点并重新解算。&lt;br&gt;&lt;b&gt;输出&lt;/b&gt;：报告 JSON（与 &lt;code&gt;resect solve --format json&lt;/code&gt; 相同）；残差点图层，每个控制点一个 PointZ 要素，采用控制点的坐标参考系（id, use, X, Y, Z, vx, vy, |v| = 像片坐标 v（mm），v_px，Baarda w 检验值 wx, wy）；摄影中心 PointZ 图层，含六个外方位元素及其 σ (std_…)、σ0，有坐标参考系时还含 WGS 84 位置和 yaw/pitch/roll；可选择将外方位元素写入影像元数据（同 &lt;i&gt;将外方位元素写入影像元数据&lt;/i&gt;）。&lt;br&gt;角度：&lt;b&gt;pok&lt;/b&gt; = φ-ω-κ 或 &lt;b&gt;opk&lt;/b&gt; = ω-φ-κ，单位为 deg、rad 或 gon。&lt;br&gt;</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="167" />
            <source>Image x (mm) or col (px) field</source>
            <translation>像点 x (mm) 或列 (像素) 字段</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="168" />
            <source>Image y (mm) or row (px) field</source>
            <translation>像点 y (mm) 或行 (像素) 字段</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="172" />
            <source>Use field (1/0, yes/no, check)</source>
            <translation>使用字段（1/0、yes/no、check）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="129" />
            <source>photogrammetry,resection,exterior orientation,camera pose,gcp,collinearity,pyramid</source>
            <translation>photogrammetry,resection,exterior orientation,camera pose,gcp,collinearity,pyramid,摄影测量,后方交会,外方位元素,控制点,共线方程,金字塔法</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="162" />
            <source>Control points (point layer or table)</source>
            <translation>控制点（点图层或表）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="165" />
            <source>…or a GCP CSV file (id, x, y | col, row, X, Y, Z[, use])</source>
            <translation>…或控制点 CSV 文件 (id, x, y | col, row, X, Y, Z[, use])</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="177" />
            <source>Image coordinates (auto: from the field names x, y or col, row)</source>
            <translation>像点坐标（自动：根据字段名 x, y 或 col, row）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="180" />
            <source>CRS of the ground coordinates (for a table, or a layer in an undefined CRS)</source>
            <translation>地面坐标的坐标参考系（用于表，或坐标参考系未定义的图层）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="183" />
            <source>Camera JSON</source>
            <translation>相机 JSON</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="184" />
            <source>Focal length f (mm)</source>
            <translation>焦距 f (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="185" />
            <source>Principal point x0 (mm, photo system)</source>
            <translation>像主点 x0（mm，像平面坐标系）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="186" />
            <source>Principal point y0 (mm, photo system)</source>
            <translation>像主点 y0（mm，像平面坐标系）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="187" />
            <source>Pixel size px (mm)</source>
            <translation>像元大小 px (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="188" />
            <source>Pixel size py (mm, empty: px)</source>
            <translation>像元大小 py（mm，留空：同 px）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="189" />
            <source>Image width W (pixels)</source>
            <translation>影像宽度 W（像素）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="190" />
            <source>Image height H (pixels)</source>
            <translation>影像高度 H（像素）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="202" />
            <source>Angle convention (pok = φ-ω-κ, opk = ω-φ-κ)</source>
            <translation>转角系统（pok = φ-ω-κ，opk = ω-φ-κ）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="208" />
            <source>Frame (auto: local with a geodetic CRS, else cartesian; cartesian: the coordinates as they are; local: topocentric ENU; grid: the map coordinates)</source>
            <translation>解算坐标系（自动：有大地坐标参考系时用局部坐标系，否则用笛卡尔坐标；笛卡尔：坐标原样使用；局部：站心东北天 ENU；格网：地图坐标）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="212" />
            <source>Robust estimation (RANSAC with P3P, outliers left out)</source>
            <translation>稳健估计（RANSAC + P3P，剔除粗差点）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="214" />
            <source>Data snooping, Baarda's w-test (flag: name the suspect; iterate: remove it and re-solve; off)</source>
            <translation>数据探测，Baarda w 检验（标记：指出可疑点；迭代：剔除后重新解算；关闭）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="219" />
            <source>RANSAC threshold on |v| (image unit, or with one: 2px, 0.01mm)</source>
            <translation>RANSAC 的 |v| 阈值（像点单位，或带单位：2px、0.01mm）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="221" />
            <source>RANSAC confidence (0..1)</source>
            <translation>RANSAC 置信度 (0..1)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="223" />
            <source>RANSAC: most triples drawn</source>
            <translation>RANSAC：最多抽取的三点组数</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="225" />
            <source>RANSAC random seed (reproducible draws)</source>
            <translation>RANSAC 随机种子（可重复抽样）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="227" />
            <source>A-priori image σ (mm) where the points give none</source>
            <translation>点未给出时的像点先验 σ (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="229" />
            <source>Maximum iterations</source>
            <translation>最大迭代次数</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="236" />
            <source>Image to write the orientation into (optional)</source>
            <translation>写入外方位元素的影像（可选）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="241" />
            <source>Residuals</source>
            <translation>残差</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="244" />
            <source>Projection centre</source>
            <translation>摄影中心</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="246" />
            <source>σ0 (mm)</source>
            <translation>σ0 (mm)</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="247" />
            <source>Control points used</source>
            <translation>使用的控制点</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="248" />
            <source>Converged</source>
            <translation>已收敛</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="420" />
            <source>{} control points ({} used); solving ({}, frame {})</source>
            <translation>{} 个控制点（使用 {} 个）；正在解算（{}，坐标系 {}）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="449" />
            <source>centre {}; σ0 = {} mm</source>
            <translation>摄影中心 {}；σ0 = {} mm</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="195" />
            <source>Distortion {} (Brown, photo mm)</source>
            <translation>畸变参数 {}（Brown 模型，像平面 mm）</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="408" />
            <source>Fields: {}</source>
            <translation>字段：{}</translation>
        </message>
        <message>
            <location filename="../../plugin/processing/resection_algorithm.py" line="431" />
            <source>warning [{}]: {}</source>
            <translation>警告 [{}]：{}</translation>
        </message>
        <message>
            <location filename="../../plugin/resect_plugin.py" line="52" />
            <source>Resect: space resection</source>
            <translation>Resect：空间后方交会</translation>
        </message>
        <message>
            <location filename="../../plugin/resect_plugin.py" line="54" />
            <source>Exterior orientation of an image from ground control points</source>
            <translation>由地面控制点求解影像的外方位元素</translation>
        </message>
        <message>
            <location filename="../../plugin/resect_plugin.py" line="57" />
            <source>Resect</source>
            <translation>Resect</translation>
        </message>
        <message>
            <location filename="../../plugin/resect_plugin.py" line="59" />
            <source>Resect toolbar</source>
            <translation>Resect 工具栏</translation>
        </message>
        <message>
            <location filename="../../plugin/resect_plugin.py" line="41" />
            <source>Could not register the Resect Processing provider</source>
            <translation>无法注册 Resect 处理工具提供者</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="370" />
            <source>Keep it out</source>
            <translation>剔除该点</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="370" />
            <source>Keep them out</source>
            <translation>剔除这些点</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="183" />
            <source>Warnings</source>
            <translation>警告</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="187" />
            <source>Metadata written</source>
            <translation>已写入的元数据</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="200" />
            <source>Save report JSON…</source>
            <translation>保存报告 JSON…</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="202" />
            <source>Write metadata</source>
            <translation>写入元数据</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="204" />
            <source>Write the orientation into the image's metadata (the pixels are never touched)</source>
            <translation>将外方位元素写入影像元数据（绝不改动像素）</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="224" />
            <source>Copy report</source>
            <translation>复制报告</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="356" />
            <source>{0} and {1}</source>
            <translation>{0} 和 {1}</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="365" />
            <source>Pose found with points {0} left out (they disagree by {1} px); keep them out?</source>
            <translation>去掉点 {0} 后得到位姿（它们相差 {1} 像素）；是否剔除它们？</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="387" />
            <source>Removed by data snooping: {0}.</source>
            <translation>被数据探测移除：{0}。</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="388" />
            <source>Left out by the robust solve: {0}.</source>
            <translation>被稳健解算剔除：{0}。</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="389" />
            <source>The robust solve disagrees with: {0}.</source>
            <translation>与稳健解算不一致：{0}。</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="390" />
            <source>Above the critical value only because of the suspect (not flagged): {0}.</source>
            <translation>仅因可疑点而超过临界值（不予标记）：{0}。</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="152" />
            <source>value</source>
            <translation>值</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="152" />
            <source>σ</source>
            <translation>σ</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="152" />
            <source>unit</source>
            <translation>单位</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="315" />
            <source>No warnings.</source>
            <translation>无警告。</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="325" />
            <source>Solved.</source>
            <translation>已解算。</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="327" />
            <source>Not converged.</source>
            <translation>未收敛。</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="362" />
            <source>Pose found with point {0} left out (it disagrees by {1} px); keep it out?</source>
            <translation>去掉点 {0} 后得到位姿（它相差 {1} 像素）；是否剔除该点？</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="306" />
            <source>σ0 = {0} mm{1} · {2} of {3} points used · {4}, {5} iterations · angles {6} · frame {7}</source>
            <translation>σ0 = {0} mm{1} · 使用 {3} 个点中的 {2} 个 · {4}，迭代 {5} 次 · 转角 {6} · 坐标系 {7}</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="385" />
            <source>Point {0} is the suspected gross error{1}: check its id, its image point and its ground coordinates.</source>
            <translation>点 {0} 是可疑粗差{1}：请检查其编号、影像点及地面坐标。</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="314" />
            <source>Warnings ({0})</source>
            <translation>警告（{0}）</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="319" />
            <source>point {0}: </source>
            <translation>点 {0}：</translation>
        </message>
        <message>
            <location filename="../../plugin/result_widget.py" line="325" />
            <source>Solved in {0:.1f} ms.</source>
            <translation>解算用时 {0:.1f} 毫秒。</translation>
        </message>
        <message>
            <location filename="../../plugin/scale_bar.py" line="47" />
            <source>No residual vectors</source>
            <translation>无残差矢量</translation>
        </message>
        <message>
            <location filename="../../plugin/scale_bar.py" line="48" />
            <source>Residual vectors ×{0}: the bar is {1} px</source>
            <translation>残差矢量放大 {0} 倍：比例尺条代表 {1} 像素</translation>
        </message>
        <message>
            <location filename="../../plugin/solver.py" line="258" />
            <source>Resect: solving</source>
            <translation>Resect：正在解算</translation>
        </message>
        <message>
            <location filename="../../plugin/solver.py" line="244" />
            <source>internal error in the solver: {0}</source>
            <translation>解算器内部错误：{0}</translation>
        </message>
    </context>
</TS>
