<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">🍔</robot>
