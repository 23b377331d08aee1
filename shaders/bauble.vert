// Bauble vertex shader: the exercise's, written against its interface (EXERCISE.md).
// Quirk kept on purpose: the world_* varyings are all in eye (view) space.
precision highp float;

attribute vec4 aVertexPosition;
attribute vec4 aVertexColor;
attribute vec3 aVertexNormal;
attribute vec3 aVertexTangent;
attribute vec3 aVertexBitangent;
attribute vec2 aTextureCoord;

uniform vec4 lightPos;
uniform mat4 uModelMatrix;
uniform mat4 uModelNormalMatrix;
uniform mat4 uViewMatrix;
uniform mat4 uModelViewMatrix;
uniform mat4 uProjectionMatrix;

varying vec4 world_normal;
varying vec4 world_pos;
varying vec4 world_light;
varying vec4 world_tang;
varying vec4 world_bitang;
varying vec4 color;
varying vec2 texCoord;

void main() {
    world_normal = uViewMatrix * uModelNormalMatrix * vec4(aVertexNormal, 0.0);
    world_tang = uViewMatrix * uModelNormalMatrix * vec4(aVertexTangent, 0.0);
    world_bitang = uViewMatrix * uModelNormalMatrix * vec4(aVertexBitangent, 0.0);
    world_pos = uModelViewMatrix * aVertexPosition;
    world_light = uModelViewMatrix * lightPos;
    gl_Position = uProjectionMatrix * world_pos;
    color = aVertexColor;
    texCoord = aTextureCoord;
}
