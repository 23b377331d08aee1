export default /*glsl*/`
  precision highp float;
  uniform vec4 uCameraPos;             // never set by the framework: (0,0,0,0), the eye-space camera
  uniform sampler2D uSamplerTexture;   // base colour, unit 0
  uniform sampler2D uSamplerNormalMap; // tangent-space normal map, unit 1
  uniform samplerCube uSamplerEnvMap;  // environment cube map, unit 2
  uniform mat4 uViewSkyboxMatrix;      // the skybox's view matrix itself (not its inverse)

  varying vec4 world_normal;
  varying vec4 world_pos;
  varying vec4 world_light;
  varying vec4 color;
  varying vec2 texCoord;
  varying vec4 world_tang;
  varying vec4 world_bitang;


  // ======== TASK 1a) ========
  // The exercise's starting point, laid out as the course's fragmentShader.js lays it out
  // (EXERCISE.md, "The fragment shader's template, outside the regions"): every task at its default.
  vec2 computeDiffuseSpecIntens(in vec3 position, in vec3 normal, in vec3 cameraPos, in vec3 lightPos)
  {
    return vec2(1, 0);
  }
  // ====== END TASK 1a) ======


  void main(void) {
    float ambient=0.3;
    float diffuse=0.9;
    float specular=0.5;


    // ======== TASK 2b) ========
    vec4 txtColor = color;
    // ======== END TASK 2b) ========


    // ======== TASK 3a) ========
    vec3 normal = normalize(world_normal.xyz);
    // ======== END TASK 3a) ========


    // Phong model
    vec2 diffuseIntensitySpec = computeDiffuseSpecIntens(world_pos.xyz, normal, uCameraPos.xyz, world_light.xyz);
    vec4 vColor = txtColor*(diffuseIntensitySpec.x * diffuse + diffuseIntensitySpec.y * specular + ambient);
    vColor[3] = 1.0;


    // ======== TASK 4a) ========
    vec4 colReflected = vec4(0.0, 0.0, 0.0, 0.0);
    // ======== END TASK 4a) ========


    gl_FragColor = vColor + 0.8 * colReflected;
  }
  `;
