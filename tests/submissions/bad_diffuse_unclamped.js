// fragmentShader.js (vc10 test corpus)
export default /*glsl*/`
// The course solution's bauble fragment shader, from EXERCISE.md ("The course's solution, in words").
precision highp float;

varying vec4 world_normal;
varying vec4 world_pos;
varying vec4 world_light;
varying vec4 world_tang;
varying vec4 world_bitang;
varying vec4 color;
varying vec2 texCoord;

uniform vec4 uCameraPos;             // never set by the framework: (0,0,0,0), the eye-space camera
uniform sampler2D uSamplerTexture;   // unit 0
uniform sampler2D uSamplerNormalMap; // unit 1
uniform samplerCube uSamplerEnvMap;  // unit 2
uniform mat4 uViewSkyboxMatrix;      // the skybox view matrix itself

// TASK 1: Phong
vec2 computeDiffuseSpecIntens(in vec3 position, in vec3 normal, in vec3 cameraPos, in vec3 lightPos) {
    vec3 N = normalize(normal);
    vec3 L = normalize(lightPos - position);
    vec3 V = normalize(cameraPos - position);
    vec3 R = reflect(-L, N);
    float diffuse = dot(N, L);
    float specular = pow(clamp(dot(R, V), 0.0, 1.0), 50.0);
    return vec2(diffuse, specular);
}
// END TASK 1

void main() {
    vec3 position = world_pos.xyz;
    vec3 cameraPos = uCameraPos.xyz;
    vec3 lightPos = world_light.xyz;

    // TASK 2: Texture
    vec4 txtColor = texture2D(uSamplerTexture, texCoord);
    // END TASK 2

    // TASK 3: Normal mapping
    vec3 N = normalize(world_normal.xyz);
    vec3 T = normalize(world_tang.xyz);
    vec3 B = normalize(world_bitang.xyz);
    vec3 nm = normalize(2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - 1.0);
    vec3 normal = normalize(T * nm.x + B * nm.y + N * nm.z);
    // END TASK 3

    vec2 I = computeDiffuseSpecIntens(position, normal, cameraPos, lightPos);
    vec4 vColor = txtColor * (I.x * 0.9 + I.y * 0.5 + 0.3);
    vColor.a = 1.0;

    // TASK 4: Reflection
    vec3 V = normalize(cameraPos - position);
    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);
    vec3 r = reflect(normalize(position - cameraPos), normal);
    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;
    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;
    // END TASK 4

    gl_FragColor = vColor + 0.8 * colReflected;
}
`;
