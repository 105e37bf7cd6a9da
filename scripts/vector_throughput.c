// Vector throughput of this machine's cores: instruction kinds in, cycles per instruction out.
//
// Why: BENCHMARKS.md's bound for the fill-bound rows divides the exact per-pixel operation
// count by what one core can issue; this measures that instead of quoting a data sheet.
// Each kind runs as 8 independent streams (throughput, not latency), the best of 5 runs; the
// clock comes from a dependent `imul` chain (3 cycles each on Intel cores since Sandy Bridge).
// Build and run (about 5 s):  gcc -O1 -mavx2 -mfma -o /tmp/vt scripts/vector_throughput.c && /tmp/vt
#include <stdio.h>
#include <stdint.h>
#include <time.h>
static double now(void){struct timespec t;clock_gettime(CLOCK_MONOTONIC,&t);return t.tv_sec+t.tv_nsec*1e-9;}
#define N 20000000L
#define BODY(INS) BODYX(INS, vbroadcastsd, one)
#define BODYF(INS) BODYX(INS, vbroadcastss, onef)
#define BODYX(INS,BC,K) \
  static double run_##INS(void){ double best=1e9; for(int rep=0;rep<5;rep++){ double t0=now(); long n=N; \
   __asm__ volatile( \
    #BC " %1, %%ymm0\n vmovapd %%ymm0,%%ymm1\n vmovapd %%ymm0,%%ymm2\n vmovapd %%ymm0,%%ymm3\n vmovapd %%ymm0,%%ymm4\n vmovapd %%ymm0,%%ymm5\n vmovapd %%ymm0,%%ymm6\n vmovapd %%ymm0,%%ymm7\n vmovapd %%ymm0,%%ymm8\n" \
    "1:\n" \
    #INS " %%ymm8, %%ymm0, %%ymm0\n" #INS " %%ymm8, %%ymm1, %%ymm1\n" #INS " %%ymm8, %%ymm2, %%ymm2\n" #INS " %%ymm8, %%ymm3, %%ymm3\n" \
    #INS " %%ymm8, %%ymm4, %%ymm4\n" #INS " %%ymm8, %%ymm5, %%ymm5\n" #INS " %%ymm8, %%ymm6, %%ymm6\n" #INS " %%ymm8, %%ymm7, %%ymm7\n" \
    "dec %0\n jnz 1b\n" : "+r"(n) : "m"(K) : "ymm0","ymm1","ymm2","ymm3","ymm4","ymm5","ymm6","ymm7","ymm8","cc"); \
   double t=now()-t0; if(t<best)best=t;} return best/(N*8.0); }
#define BODY1X(INS,BC,K) \
  static double run_##INS(void){ double best=1e9; for(int rep=0;rep<5;rep++){ double t0=now(); long n=N/4; \
   __asm__ volatile( \
    #BC " %1, %%ymm8\n" \
    "1:\n" \
    #INS " %%ymm8, %%ymm0\n" #INS " %%ymm8, %%ymm1\n" #INS " %%ymm8, %%ymm2\n" #INS " %%ymm8, %%ymm3\n" \
    #INS " %%ymm8, %%ymm4\n" #INS " %%ymm8, %%ymm5\n" #INS " %%ymm8, %%ymm6\n" #INS " %%ymm8, %%ymm7\n" \
    "dec %0\n jnz 1b\n" : "+r"(n) : "m"(K) : "ymm0","ymm1","ymm2","ymm3","ymm4","ymm5","ymm6","ymm7","ymm8","cc"); \
   double t=now()-t0; if(t<best)best=t;} return best/(N/4*8.0); }
static double one=1.0000001; static float onef=1.0000001f;
BODY(vaddpd) BODY(vmulpd) BODY(vdivpd) BODYF(vaddps) BODYF(vmulps) BODYF(vdivps) BODYF(vfmadd231ps) BODY(vfmadd231pd)
#define BODY1(INS) BODY1X(INS, vbroadcastsd, one)
#define BODY1F(INS) BODY1X(INS, vbroadcastss, onef)
BODY1(vsqrtpd) BODY1F(vsqrtps) BODY1F(vrsqrtps)
static double clock_ns(void){ double best=1e9; for(int rep=0;rep<5;rep++){ double t0=now(); long n=N*5;
  __asm__ volatile("mov $1,%%eax\n mov $1,%%ebx\n1:\n imul %%rbx,%%rax\n imul %%rbx,%%rax\n imul %%rbx,%%rax\n imul %%rbx,%%rax\n sub $1,%0\n jnz 1b\n":"+r"(n)::"rax","rbx","cc");
  double t=now()-t0; if(t<best)best=t;} return best/(N*5*4.0*3.0); }
int main(void){
  double c=clock_ns(); printf("clock: %.2f GHz (dependent imul chain, 3 cycles each)\n", 1e-9/c);
  struct {const char*n; double(*f)(void);} t[]={{"vaddpd ymm",run_vaddpd},{"vmulpd ymm",run_vmulpd},{"vfmadd231pd ymm",run_vfmadd231pd},{"vdivpd ymm",run_vdivpd},{"vsqrtpd ymm",run_vsqrtpd},
   {"vaddps ymm",run_vaddps},{"vmulps ymm",run_vmulps},{"vfmadd231ps ymm",run_vfmadd231ps},{"vdivps ymm",run_vdivps},{"vsqrtps ymm",run_vsqrtps},{"vrsqrtps ymm",run_vrsqrtps}};
  for(unsigned i=0;i<sizeof t/sizeof t[0];i++){ double s=t[i].f(); printf("%-16s %.3f cycles per instruction (%.2f per cycle)\n", t[i].n, s/c, c/s);} }
